# expect: 5 links: expected a list of links, found a mapping
name: corpus_arm
gravity: [0.0, 0.0, -9.81]
links:
  link1:
    joint: { type: revolute, axis: [0, 0, 1] }
