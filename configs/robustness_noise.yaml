# Beyond the paper: success of every agent as the simulated detector gets noisier.
# noise_scale multiplies every error rate of the profile (0 = oracle detections, 1 = the
# profile as documented, 2 = twice its error rates); see sernav/data/noise/.
name: robustness_noise
title: "Robustness: SR / SPL against detector noise scale on hm3d-like"
description: >
  Every agent with the yolo+gdino profile at noise scales 0 to 2.
base:
  dataset: hm3d-like
  split: val
  perception: {noise: yolo+gdino}
grids:
  - agent: [frontier, vlfm, apexnav, sernav]
    noise_scale: [0.0, 0.25, 0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0]
labels:
  agent: {frontier: Nearest frontier, vlfm: VLFM, apexnav: ApexNav, sernav: SER-Nav}
table:
  rows: [agent]
  columns: [noise_scale]
  metrics: [success]
plots:
  - {kind: curve, name: robustness, title: "SR / SPL over noise scale", x: noise_scale,
     series: agent, y: [success, spl]}
