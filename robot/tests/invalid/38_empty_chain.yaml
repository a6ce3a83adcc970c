# expect: 4 links: robot has no links
name: corpus_arm
gravity: [0.0, 0.0, -9.81]
links: []
