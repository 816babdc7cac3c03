# The LiDAR-degenerate scenarios over five seeds, and the well-constrained
# control `steady` (where a camera update must do no harm: LIO+SD ≤ LIO-only is
# judged on its median, the seeds differ by ±10 %): one seed of the cave or the
# valley says little (a small change moves LIO-only on the cave from 0.24 to
# 0.74 m), and three can mislead (a change better on seeds 1-3 was worse on 4
# and 5), so compare configurations on the median and range of the seeds
# table (report/seeds.md). xfeat_lg (≈ 0.2x real time here) is left out to keep
# the plan near 40 minutes on 2 cores (simulation included; the corridor, 40 s
# sequences with light switches, adds about 15, corridor_shake about 15 more).
name: seeds
configurations: [lio, sd, orb_hd, xfeat_mnn]
sequences:
  - {name: steady, scenario: steady, seeds: [1, 2, 3, 4, 5]}
  - {name: cave, scenario: cave, seeds: [1, 2, 3, 4, 5]}
  - {name: valley, scenario: valley, seeds: [1, 2, 3, 4, 5]}
  - {name: corridor, scenario: corridor, seeds: [1, 2, 3, 4, 5]}
  # The corridor in steady light under aggressive handheld shaking with motion blur (issue 26;
  # 10 ms exposure rendered over up to 24 sub-exposures: ~100 s of simulation per seed).
  - {name: corridor_shake, scenario: corridor_shake, seeds: [1, 2, 3, 4, 5]}
  # LiDAR-inertial cases (issue 20; 40 s each, the scenarios' default): a biased IMU,
  # the rear 50 deg blocked; hall: the motion onset, tunnel: weak along the axis.
  - {name: hall, scenario: hall, seeds: [1, 2, 3, 4, 5]}
  - {name: tunnel, scenario: tunnel, seeds: [1, 2, 3, 4, 5]}
