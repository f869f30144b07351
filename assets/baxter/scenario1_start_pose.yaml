# Written by reflex_find_start_pose; regenerate rather than edit (README.md, "Scenario 1's start pose").
# A start pose for the paper's scenario 1 where the maximum of m over the self-motion
# manifold along the path lies strictly inside the joint limits (no joint within
# limit_zone of a limit while following it at follow_alpha, none within
# min_sweep_margin at any alpha of the sweep).
method: >-
  Seeded uniform draws within the joint limits shrunk by start_margin; kept if the hand
  is in the box (base frame) and m/m_max at the start is within start_m; then the
  scenario-1 path (the hand rises lift along z in rise_time, cubic, held until
  duration), paper preset, strict, first order, kinematic plant, at follow_alpha; kept
  if no fallback, the goal reached and no joint within limit_zone of a limit; then the
  alpha sweep: kept if every alpha keeps every joint min_sweep_margin from its limits
  and the best peak of m/m_max beats alpha = 0's by min_gain. The first such draw is
  the result. draws_with_interior_optimum counts the swept draws whose peak against
  alpha is highest strictly inside the sweep and lower by min_fall at its largest
  alpha (the paper's Fig. 3).
settings:
  seed: 1
  max_candidates: 4000
  start_margin: 0.3
  box_lower: [0.55, 0.15, -0.15]
  box_upper: [0.85, 0.75, 0.15]
  start_m: [0.5, 0.8]
  lift: 0.2
  rise_time: 4
  duration: 5
  follow_alpha: 25000
  alphas: [0, 1000, 2500, 5000, 10000, 25000, 50000, 100000, 250000, 1000000]
  limit_zone: 0.15
  min_sweep_margin: 0.3
  min_gain: 0.1
  min_fall: 0.005
found: true
draws: 4000
draws_in_box: 38
draws_followed_inside: 20
draws_passed: 1
draws_with_interior_optimum: 0
candidate: 983
q: [0.31080525126071357, -0.24950171079849293, -0.575579274073788, 1.257348631432503, 0.18559540758673787, 0.4783076385924119, 1.6538270060077425]
hand_position: [0.6518804680459684, 0.663499843712589, -0.03557057905957195]
start_m_normalised: 0.6878249433007183
best_alpha: 100000
# Margins [rad]: at the start, and the smallest over the follow run.
joints:
  - {name: left_s0, lower: -1.70167993878, upper: 1.70167993878, start_lower_margin: 2.0124851900407137, start_upper_margin: 1.3908746875192863, follow_lower_margin: 1.9852829188991024, follow_upper_margin: 1.0173152140548278}
  - {name: left_s1, lower: -2.147, upper: 1.047, start_lower_margin: 1.8974982892015069, start_upper_margin: 1.2965017107984929, follow_lower_margin: 1.6467007007838594, follow_upper_margin: 0.726334750009171}
  - {name: left_e0, lower: -3.05417993878, upper: 3.05417993878, start_lower_margin: 2.478600664706212, start_upper_margin: 3.629759212853788, follow_lower_margin: 1.2219316076473488, follow_upper_margin: 3.5783986601218474}
  - {name: left_e1, lower: -0.05, upper: 2.618, start_lower_margin: 1.3073486314325031, start_upper_margin: 1.3606513685674968, follow_lower_margin: 1.3073486314325031, follow_upper_margin: 1.18497024458701}
  - {name: left_w0, lower: -3.059, upper: 3.059, start_lower_margin: 3.244595407586738, start_upper_margin: 2.8734045924132623, follow_lower_margin: 3.1317673407863023, follow_upper_margin: 1.329956443067733}
  - {name: left_w1, lower: -1.57079632679, upper: 2.094, start_lower_margin: 2.049103965382412, start_upper_margin: 1.615692361407588, follow_lower_margin: 2.046064338842765, follow_upper_margin: 0.7667047935907425}
  - {name: left_w2, lower: -3.059, upper: 3.059, start_lower_margin: 4.712827006007743, start_upper_margin: 1.4051729939922577, follow_lower_margin: 3.9838533975193178, follow_upper_margin: 1.3423667301908473}
sweep:
  - {alpha: 0, peak_m_normalised: 0.7393560280891254, min_joint_margin: 1.1638665127770544, infeasible_ticks: 0}
  - {alpha: 1000, peak_m_normalised: 0.745618062948304, min_joint_margin: 1.166301527219638, infeasible_ticks: 0}
  - {alpha: 2500, peak_m_normalised: 0.7541730011663496, min_joint_margin: 1.1696685797866893, infeasible_ticks: 0}
  - {alpha: 5000, peak_m_normalised: 0.7676082717948691, min_joint_margin: 1.1677106863634001, infeasible_ticks: 0}
  - {alpha: 10000, peak_m_normalised: 0.8498716332272633, min_joint_margin: 1.0229935850705747, infeasible_ticks: 0}
  - {alpha: 25000, peak_m_normalised: 0.8884454290411482, min_joint_margin: 0.726334750009171, infeasible_ticks: 0}
  - {alpha: 50000, peak_m_normalised: 0.8884573961796393, min_joint_margin: 0.7256853208059593, infeasible_ticks: 0}
  - {alpha: 100000, peak_m_normalised: 0.8884573999084481, min_joint_margin: 0.7117702686917884, infeasible_ticks: 0}
  - {alpha: 250000, peak_m_normalised: 0.8884574000693576, min_joint_margin: 0.6980799070577062, infeasible_ticks: 0}
  - {alpha: 1000000, peak_m_normalised: 0.8884211527031768, min_joint_margin: 0.6848510290260257, infeasible_ticks: 0}
