urdf: a
base_link: b
tip_link: c
seed: 1
starts: 1
max_iterations: 1
estimates: [3]
