urdf: a.urdf
base_link: base
tip_link: tip
seed: 18446744073709551615
starts: 1
max_iterations: 0
estimates: [{rows: all, m_max: 1e-300, q_best: []}]
