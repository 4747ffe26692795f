# Issue 31: does context help here? SR over the world's context strength (0 = none, the
# negative control; 1 = the calibrated default; 3 = positive, the positive control;
# docs/datasets.md), for the baselines and for SER-Nav in both readings of Psi_h
# (docs/method.md), with and without activation. SR(full) - SR(no_activation) per
# reading and level is the paired column below. Measure on calibration version 3. The
# positive control proper is the positive world's bed, sofa and toilet episodes
# (docs/method.md): `--set "targets=[bed, sofa, toilet]"` runs the sweep on those targets at
# every level, in the same store (targets select episodes; cell ids do not change).
name: context_sweep
title: "Does context help here? SR over the world's context strength"
description: >
  The curve that tells how much context a world must carry before relational activation
  pays, and where the calibrated default sits on it (yolo+gdino perception).
base:
  dataset: hm3d-like
  split: val
  perception: {noise: yolo+gdino, noise_scale: 1.0}
grids:
  - agent: [frontier, vlfm, apexnav]
    context_strength: [0, 1, 3]
  - agent: [sernav]
    placement: [at_context, unseen_space]
    variant: [full, no_activation]
    context_strength: [0, 1, 3]
labels:
  agent: {frontier: Nearest frontier, vlfm: VLFM-style, apexnav: ApexNav-style, sernav: SER-Nav}
  placement: {at_context: "Psi_h at context", unseen_space: "Psi_h in unseen space"}
  variant: {full: full, no_activation: w/o activation}
table:
  rows: [agent, placement, variant]
  columns: [context_strength]
  metrics: [success]
paired:
  - {axis: variant, reference: full}
plots:
  - {kind: curve, name: context_sweep, title: "SR over context strength", x: context_strength,
     y: [success], series: agent}
