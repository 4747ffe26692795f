# Paper Table 4: efficiency. Runtime is wall time per episode on the machine that ran it
# (simulation, rendering and perception included), decision time is the agent's own
# per-step cost; neither is comparable to the paper's GPU numbers.
name: table4_efficiency
title: "Table 4: efficiency on hm3d-like"
description: >
  SR, online LLM calls per episode (0 for every agent here), mean steps, runtime in
  seconds per episode and decision-layer milliseconds per step, with yolo+gdino perception.
base:
  dataset: hm3d-like
  split: val
  perception: {noise: yolo+gdino, noise_scale: 1.0}
grids:
  - agent: [frontier, vlfm, apexnav, sernav]
labels:
  agent: {frontier: Nearest frontier, vlfm: VLFM, apexnav: ApexNav, sernav: SER-Nav}
table:
  rows: [agent]
  metrics: [success, llm_calls, steps, seconds, decision_ms]
plots:
  - {kind: scatter, name: efficiency, title: "SR against runtime", x: seconds, y: [success]}
  - {kind: bars, name: cost, title: "Cost per agent", x: agent,
     y: [steps, seconds, decision_ms]}
paper:
  caption: "Paper Table 4 (HM3D; runtime on an RTX A6000 with real models)."
  columns: [SR, LLM Calls, Steps, Runtime (s)]
  rows:
    ASCENT: [57.6, 2.0, 171.4, 190.3]
    SER-Nav: [60.5, 0.0, 144.0, 101.8]
