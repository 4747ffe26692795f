# Issue 31: the rule that picks the default placement of hypothesis nodes (Psi_h), fixed
# before it ran (docs/method.md, "Rules fixed before the next measurements"). On the
# positive-control world (context strength positive, hm3d-like val built with dataset seed
# 41, the episodes of bed, sofa and toilet: docs/datasets.md), yolo+gdino, run seed 0,
# 300 episodes spread over the houses (--episodes 300 --pick spread): the reading whose
# paired SR(full) - SR(no_activation) is larger becomes the default, if its 95% house-level
# interval lies above 0; otherwise at_context stays the default and that is the finding.
# Benchmark version 3 (calibration version 3).
name: psi_h_rule
title: "Psi_h: activation on the positive-control world, two readings"
description: >
  SER-Nav in both readings of Psi_h, with and without activation, on the positive-control
  world (context strength positive, dataset seed 41, bed / sofa / toilet episodes),
  yolo+gdino; the paired column is SR(full) - SR(no_activation) per reading.
base:
  benchmark_version: 3
  dataset: hm3d-like
  split: val
  dataset_seed: 41
  context_strength: positive
  targets: [bed, sofa, toilet]
  seed: 0
  agent: {name: sernav, sernav: {decision: {radius: 2.3, theta: 0.45}}}
  perception: {noise: yolo+gdino, noise_scale: 1.0}
grids:
  - placement: [at_context, unseen_space]
    variant: [full, no_activation]
labels:
  placement: {at_context: "Psi_h at context", unseen_space: "Psi_h in unseen space"}
  variant: {full: full, no_activation: w/o activation}
table:
  rows: [placement, variant]
  metrics: [success, spl, soft_spl]
paired:
  - {axis: variant, reference: full}
