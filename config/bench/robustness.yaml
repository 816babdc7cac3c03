# Robustness curves: APE against the severity of one simulator parameter,
# per configuration (the report draws one curve per configuration and sweep).
name: robustness
configurations: [sd, orb_hd, sp_lg, xfeat_mnn]
timeout_s: 1800
sweeps:
  - name: switches            # sudden global illumination switches (1: 90 % darker)
    scenario: steady
    seed: 1
    duration_s: 30
    key: illumination.switches
    values: [0, 0.25, 0.5, 0.75, 0.9]
  - name: low_light           # a low-light section (1: 1 % of the light)
    scenario: cave
    seed: 1
    duration_s: 30
    key: illumination.low_light
    values: [0, 0.5, 0.8, 0.95]
  - name: turns               # abrupt rotations (1: scenario default)
    scenario: quad
    seed: 1
    duration_s: 30
    key: motion.turns
    values: [0.5, 1, 1.5, 2]
