# The default benchmark (same as `hylivo bench --plan default`): the five
# simulated scenarios × every configuration. Models that are missing make
# their configurations "skipped", not failed.
name: default
configurations: [lio, sd, orb_hd, sp_sg, sp_lg, xfeat_mnn, xfeat_lg]
sequences:
  - {name: steady, scenario: steady, seed: 1}
  - {name: quad, scenario: quad, seed: 1}
  - {name: cave, scenario: cave, seed: 1}
  - {name: valley, scenario: valley, seed: 1}
  - {name: corridor, scenario: corridor, seed: 1}
