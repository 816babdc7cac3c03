# The scenarios where sparse-direct's patches fail once its illumination normalisation is off (raw images,
# as FAST-LIVO2 aligns them): the cave under a headlamp, and the LiDAR-degenerate corridor with lamps
# switching. `run_set` gives every configuration the same run keys. Measured (src/hybrid/README.md, "Uneven
# light"; medians over the five seeds, APE RMSE: cave sd 0.117, orb_hd 0.086, xfeat_mnn 0.094 m; corridor
# sd 0.131, orb_hd 0.132, xfeat_mnn 0.049 m; this plan gives the same values seed by seed). 16 minutes on
# 2 cores, simulation included.
name: raw_images
configurations: [sd, orb_hd, xfeat_mnn]
sequences:
  - {name: cave_raw, scenario: cave, seeds: [1, 2, 3, 4, 5],
     run_set: [vio.illumination_window_px=0, vio.patch_variance_scale=1000]}
  - {name: corridor_raw, scenario: corridor, seeds: [1, 2, 3, 4, 5],
     run_set: [vio.illumination_window_px=0, vio.patch_variance_scale=1000]}
