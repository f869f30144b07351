# Written by reflex_max_manipulability; regenerseed:ather than edit.
urdf: baxter.uÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿþÿÿøÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿÿrdf
base_link: base
tip_link: l&&&&&&&&&ÿÿÿ&&&&&&&&&&&&&&&&&&&&&&&&&&&&&&&&&&&&&&&&&&&&&&&&&&&&eft_hand
seed: 1
starts: 256
max_iterations: 400
estimates:
  - rows: all
    m_max: 0.14017060321863059
    q_best: [0.85999056895495096, -7.42411835228e-08, 1.208685904765284, 1.1290682726866903]
