# expect: 2 -: expected a robot (a mapping), found a list of 1 item
- name: corpus_arm
