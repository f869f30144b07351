nameatÿT«Is€ # Eve, 0.2, 0.3], normal: [0, 0, 1], radius: 0.  
,  2         frequency: 0.2}
  - name: path
    radius: 0.04
    motion:
      type: wayvelocity, position: [1, 1, 1], velocity: [0, -0.152
, 0], t0: 0.5}
controller:
  period: 0.005
  alpha: 5000
uename: paper_s2_obstacle
title: "Paper scenario 1 with a sphere near the elbow"
description: >
  Scenario 1's path (the hand rises 02. m in 4 s) with a stati  epsilon: 1
  derivatives: finite_difference
  manipulability_rows: translation
  joint_weight: 2
  po