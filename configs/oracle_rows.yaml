# Issue 31, the two oracle rows (docs/method.md, "Oracle rows"): how much the relations and
# the mechanism could give in the default world, each paired against SER-Nav full on the
# same episodes. Both rows read ground truth and are marked ORACLE: never method rows.
#  - World-truth relations: the relation set built from the generator's own co-occurrence
#    table (the upper bound of any relation set here; also Table 5's last row).
#  - Oracle goal hypothesis: a hypothesis placed at the true goal when informative context
#    is first detected (the upper bound of the mechanism).
# w/o activation is the floor both are read against (the same cell as Table 2's row).
name: oracle_rows
title: "Oracle rows: the relations' and the mechanism's upper bounds on hm3d-like"
description: >
  SER-Nav full, w/o activation, with world-truth relations (ORACLE) and with the oracle goal
  hypothesis (ORACLE); yolo+gdino perception, the paper's R = 2.3 m and theta = 0.45.
base:
  dataset: hm3d-like
  split: val
  agent: {name: sernav}
  perception: {noise: yolo+gdino, noise_scale: 1.0}
grids:
  - variant: [full, no_activation]
  - relations: ["oracle:world-truth"]
  - oracle_goal: [true]
labels:
  variant: {full: SER-Nav Full, no_activation: w/o Activation Bias}
  relations: {default: Default Relation, "oracle:world-truth": "World-truth relations (ORACLE)"}
  oracle_goal: {"false": "-", "true": "Oracle goal hypothesis (ORACLE)"}
table:
  rows: [variant, relations, oracle_goal]
  metrics: [success, spl, soft_spl]
paired:
  - {axis: variant, reference: full}
  - {axis: relations, reference: default}
  - {axis: oracle_goal, reference: false}
plots:
  - {kind: bars, name: oracle_rows, title: "Oracle rows", x: relations,
     y: [success, spl, soft_spl]}
