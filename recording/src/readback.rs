//! Reads a `.rrd` recording back with Rerun's own decoder (`re_log_encoding`),
//! for tests and tools that check what a run recorded.

use rerun::external::re_log_types::{LogMsg, StoreKind};
use rerun::log::Chunk;
use rerun::{ComponentIdentifier, TimelineName};
use std::collections::BTreeSet;
use std::io::BufReader;
use std::path::Path;

/// Why a recording could not be read back.
#[derive(Debug, thiserror::Error)]
pub enum ReadbackError {
    /// The file could not be opened.
    #[error("cannot open {path}: {source}")]
    Open {
        /// The file.
        path: String,
        /// The file system's error.
        #[source]
        source: std::io::Error,
    },
    /// The file is not an `.rrd` recording Rerun's decoder reads.
    #[error("{path} is not a readable rerun recording: {reason}")]
    Decode {
        /// The file.
        path: String,
        /// The decoder's error.
        reason: String,
    },
}

/// One row of a component: the time on the requested timeline and the values.
#[derive(Clone, Debug, PartialEq)]
pub struct Row<T> {
    /// Time on the timeline (sequence number, or nanoseconds for durations);
    /// `None` for static data.
    pub time: Option<i64>,
    /// The row's values.
    pub values: Vec<T>,
}

/// The decoded recording: the data store's chunks, and whether a blueprint came with it.
pub struct Recording {
    /// The recording's application id (`rodilc`), from its store info.
    pub application_id: Option<String>,
    /// The recording's name, from its properties.
    pub recording_name: Option<String>,
    /// The chunks of the recording store.
    pub chunks: Vec<Chunk>,
    /// The chunks of the blueprint store(s) sent with the recording.
    pub blueprint: Vec<Chunk>,
    /// How many blueprint activation commands came with it.
    pub blueprint_activations: usize,
}

fn component(archetype_field: &str) -> Option<ComponentIdentifier> {
    ComponentIdentifier::try_new(archetype_field).ok()
}

fn timeline_name(name: &str) -> Option<TimelineName> {
    TimelineName::try_new(name).ok()
}

macro_rules! typed_rows {
    ($(#[$doc:meta])* $name:ident, $t:ty) => {
        $(#[$doc])*
        pub fn $name(&self, entity: &str, field: &str, timeline: &str) -> Vec<Row<$t>> {
            let (Some(ident), Some(timeline)) = (component(field), timeline_name(timeline)) else {
                return Vec::new();
            };
            let mut rows: Vec<(Option<i64>, rerun::log::RowId, Vec<$t>)> = Vec::new();
            for chunk in self.chunks_of(entity) {
                let indices = chunk.iter_component_indices(timeline, ident);
                for ((time, row_id), values) in indices.zip(chunk.iter_slices::<$t>(ident)) {
                    let time = (!chunk.is_static()).then(|| time.as_i64());
                    rows.push((time, row_id, values.to_vec()));
                }
            }
            rows.sort_by(|a, b| a.0.cmp(&b.0).then(a.1.cmp(&b.1)));
            rows.into_iter()
                .map(|(time, _, values)| Row { time, values })
                .collect()
        }
    };
}

impl Recording {
    /// Decodes every message of the file.
    pub fn read(path: &Path) -> Result<Self, ReadbackError> {
        let shown = path.display().to_string();
        let file = std::fs::File::open(path).map_err(|source| ReadbackError::Open {
            path: shown.clone(),
            source,
        })?;
        let decode = |reason: String| ReadbackError::Decode {
            path: shown.clone(),
            reason,
        };
        let decoder =
            rerun::external::re_log_encoding::DecoderApp::decode_eager(BufReader::new(file))
                .map_err(|e| decode(e.to_string()))?;
        let mut out = Recording {
            application_id: None,
            recording_name: None,
            chunks: Vec::new(),
            blueprint: Vec::new(),
            blueprint_activations: 0,
        };
        for msg in decoder {
            match msg.map_err(|e| decode(e.to_string()))? {
                LogMsg::SetStoreInfo(info) => {
                    if info.info.store_id.kind() == StoreKind::Recording {
                        out.application_id = Some(info.info.application_id().to_string());
                    }
                }
                LogMsg::ArrowMsg(store, msg) => {
                    let chunk = Chunk::from_arrow_msg(&msg).map_err(|e| decode(e.to_string()))?;
                    match store.kind() {
                        StoreKind::Recording => out.chunks.push(chunk),
                        StoreKind::Blueprint => out.blueprint.push(chunk),
                    }
                }
                LogMsg::BlueprintActivationCommand(_) => out.blueprint_activations += 1,
            }
        }
        out.recording_name = out
            .strings("/__properties", "RecordingInfo:name", super::TRIAL_TIMELINE)
            .into_iter()
            .next();
        Ok(out)
    }

    /// The ranges `[min, max]` of every `ScalarAxis` view property in the
    /// blueprint(s), in logging order.
    pub fn blueprint_axis_ranges(&self) -> Vec<[f64; 2]> {
        let Some(ident) = component("ScalarAxis:range") else {
            return Vec::new();
        };
        self.blueprint
            .iter()
            .filter(|c| c.entity_path().to_string().ends_with("/ScalarAxis"))
            .flat_map(|c| {
                c.iter_slices::<[f64; 2]>(ident)
                    .flat_map(|s| s.to_vec())
                    .collect::<Vec<_>>()
            })
            .collect()
    }

    /// Each `ScalarAxis` range of the blueprint(s) with the name of its view, in
    /// logging order (the recorder sends the blueprint again as cases start and end;
    /// the last of a name is the view as the recording opens).
    pub fn blueprint_view_axis_ranges(&self) -> Vec<(String, [f64; 2])> {
        let (Some(range), Some(name)) = (
            component("ScalarAxis:range"),
            component("ViewBlueprint:display_name"),
        ) else {
            return Vec::new();
        };
        let view_name = |view: &str| {
            self.blueprint
                .iter()
                .filter(|c| c.entity_path().to_string() == view)
                .flat_map(|c| {
                    c.iter_slices::<String>(name)
                        .flat_map(|s| s.iter().map(|n| n.to_string()).collect::<Vec<_>>())
                        .collect::<Vec<_>>()
                })
                .next_back()
                .unwrap_or_default()
        };
        self.blueprint
            .iter()
            .filter_map(|c| {
                let path = c.entity_path().to_string();
                let view = path.strip_suffix("/ScalarAxis")?.to_string();
                let ranges: Vec<[f64; 2]> = c
                    .iter_slices::<[f64; 2]>(range)
                    .flat_map(|s| s.to_vec())
                    .collect();
                Some((view, ranges))
            })
            .flat_map(|(view, ranges)| {
                let name = view_name(&view);
                ranges.into_iter().map(move |r| (name.clone(), r))
            })
            .collect()
    }

    /// Every entity path with data.
    pub fn entity_paths(&self) -> BTreeSet<String> {
        self.chunks
            .iter()
            .map(|c| c.entity_path().to_string())
            .collect()
    }

    /// Names of all timelines used.
    pub fn timelines(&self) -> BTreeSet<String> {
        self.chunks
            .iter()
            .flat_map(|c| c.timelines().keys().map(|t| t.to_string()))
            .collect()
    }

    fn chunks_of<'a>(&'a self, entity: &'a str) -> impl Iterator<Item = &'a Chunk> + 'a {
        self.chunks
            .iter()
            .filter(move |c| c.entity_path().to_string() == entity)
    }

    typed_rows!(
        /// The `f64` rows of `field` (e.g. `Scalars:scalars`) at `entity`, ordered by
        /// time on `timeline` and then by logging order. Temporal rows without that
        /// timeline are left out; static rows come first with `time: None`.
        f64_rows,
        f64
    );
    typed_rows!(
        /// The `[f32; 3]` rows of `field` (e.g. `Transform3D:translation`), ordered
        /// like [`Self::f64_rows`].
        vec3_rows,
        [f32; 3]
    );
    typed_rows!(
        /// The `[f32; 2]` rows of `field` (e.g. `Points2D:positions`), ordered like
        /// [`Self::f64_rows`].
        vec2_rows,
        [f32; 2]
    );
    typed_rows!(
        /// The `[f32; 4]` rows of `field` (e.g. `Boxes3D:quaternions`, `[x, y, z, w]`),
        /// ordered like [`Self::f64_rows`].
        vec4_rows,
        [f32; 4]
    );
    typed_rows!(
        /// The `u32` rows of `field` (e.g. `Points3D:colors`, packed RGBA), ordered
        /// like [`Self::f64_rows`].
        u32_rows,
        u32
    );

    /// `Scalars` rows of `entity` on `timeline`.
    pub fn scalars(&self, entity: &str, timeline: &str) -> Vec<Row<f64>> {
        self.f64_rows(entity, "Scalars:scalars", timeline)
    }

    /// Every string of `field` at `entity` (static, or temporal on `timeline`),
    /// in logging order.
    pub fn strings(&self, entity: &str, field: &str, timeline: &str) -> Vec<String> {
        let (Some(ident), Some(timeline)) = (component(field), timeline_name(timeline)) else {
            return Vec::new();
        };
        let mut out: Vec<(rerun::log::RowId, String)> = Vec::new();
        for chunk in self.chunks_of(entity) {
            let indices = chunk.iter_component_indices(timeline, ident);
            for ((_, row_id), strings) in indices.zip(chunk.iter_slices::<String>(ident)) {
                out.extend(strings.iter().map(|s| (row_id, s.to_string())));
            }
        }
        out.sort_by_key(|a| a.0);
        out.into_iter().map(|(_, s)| s).collect()
    }

    /// The latest text of a `TextDocument` at `entity`.
    pub fn text_document(&self, entity: &str) -> Option<String> {
        self.strings(entity, "TextDocument:text", super::TRIAL_TIMELINE)
            .pop()
    }

    /// Number of rows of `field` at `entity` (any timeline, static included).
    pub fn row_count(&self, entity: &str, field: &str) -> usize {
        use rerun::external::arrow::array::Array as _;
        let Some(ident) = component(field) else {
            return 0;
        };
        self.chunks_of(entity)
            .filter_map(|c| {
                c.components()
                    .get_array(ident)
                    .map(|a| a.len() - a.null_count())
            })
            .sum()
    }
}
