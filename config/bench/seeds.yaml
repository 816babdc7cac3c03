# The LiDAR-degenerate scenarios over three seeds: one seed of the cave or the
# valley says little (a small change moves LIO-only on the cave from 0.24 to
# 0.74 m), so compare configurations on the median and range of the seeds
# table (report/seeds.md). xfeat_lg (≈ 0.2x real time here) is left out to keep
# the plan near 40 minutes on 2 cores.
name: seeds
configurations: [lio, sd, orb_hd, xfeat_mnn]
sequences:
  - {name: cave, scenario: cave, seeds: [1, 2, 3]}
  - {name: valley, scenario: valley, seeds: [1, 2, 3]}
