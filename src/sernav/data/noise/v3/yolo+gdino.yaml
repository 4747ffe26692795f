# Benchmark version 3 (issue 30: calibration on whole splits; docs/perception.md, "Version 3:
# fit procedure"). Every number equals version 2's except the one the fit moved, which says
# so beside it.
# Simulated two-detector pipeline as VLFM and ApexNav run it: a closed-set YOLO detector for
# the labels that are COCO classes (listed under overrides) and Grounding DINO for the rest.
# The G-DINO part is the `gdino` profile unchanged. For COCO labels, misses and look-alike
# confusions into them are halved and confidences follow YOLO's scale -- except the confusions
# that COCO's own class definitions imply (COCO "chair" includes armchairs and office chairs,
# "tv" includes monitors): a COCO-trained detector keeps making those, so they stay at their
# gdino values. Every number carries its reason (an anchor cited in docs/perception.md, or an
# explicit assumption); parameters were chosen against the nearest-frontier and VLFM-style
# agents only, never on SER-Nav or ApexNav-style results.
name: yolo+gdino
description: YOLO for COCO-class labels, Grounding DINO for the rest (COCO classes cleaner)
version: 3                   # v3: issue 30, whole-split calibration (YOLO's far confidence)
detector: gdino              # the labels not under overrides

visibility:
  min_pixels: 100            # assumption: ~10x10 px at 640x480; below it nothing is detected

detection:                   # p_detect = (1 - miss(d)) * (1 - miss_small * smallness(area))
  miss_near: 0.10            # assumption: a large object within 1 m is still missed 1 view in 10
  miss_far: 0.60             # assumption: at 5 m (the depth cap of VLFM / ApexNav) most views miss
  near_m: 1.0                # assumption: VLFM drops detections nearer than 1 m anyway
  far_m: 5.0                 # anchor: the 5 m depth range of the HM3D ObjectNav camera
  miss_small: 0.60           # assumption: extra miss probability at the visibility threshold
  full_area_px: 4000         # assumption: from ~63x63 px on size no longer matters

confusion:                   # as gdino; COCO-label columns halved, taxonomy pairs kept
  close_factor: 0.3          # anchor: G-DINO calls a bed "couch" from afar and "bed" up close
                             #   (ApexNav paper): 30% of the confusability remains at <= near_m
  near_m: 1.0                # assumption: confusions are mostly resolved within a metre
  far_m: 4.0                 # assumption: and at full strength from 4 m
  confusability_shape: 0.15  # calibrated from the issue 13 estimate Beta(0.5, 4): most
                             #   look-alikes rarely confused, a few strongly (0.15: more so)
  mean_scale: 3.5            # calibrated (VLFM-style false-positive stops, A5): the table's
                             #   relative values times 3.5 are the mean confusabilities
  view_sectors: 8            # assumption: a confusion holds over ~45 deg of viewing direction
                             #   (the ITM field's heading correlation), then is drawn anew
  table:                     # gdino's table (reasons there), COCO-label columns halved
    sofa: {armchair: 0.06, bed: 0.02, bench: 0.015, chair: 0.015}
    armchair: {chair: 0.25, sofa: 0.125}
    chair: {armchair: 0.05, stool: 0.04, sofa: 0.015, toilet: 0.01, plant: 0.005}
    office_chair: {chair: 0.35}
    stool: {chair: 0.1, ottoman: 0.05}
    bench: {sofa: 0.05, chair: 0.04, bed: 0.02, toilet: 0.01}
    ottoman: {stool: 0.1, sofa: 0.04, chair: 0.025}
    seating: {sofa: 0.075, chair: 0.075, bench: 0.025}
    gym_equipment: {bench: 0.025, chair: 0.015}
    bed: {sofa: 0.025, bench: 0.01, dining_table: 0.005}
    dining_table: {table: 0.25, bed: 0.015, sofa: 0.01}
    coffee_table: {table: 0.25, bench: 0.015}
    desk: {table: 0.2}
    table: {dining_table: 0.075, desk: 0.1, coffee_table: 0.1}
    piano: {desk: 0.04, table: 0.04}
    toilet: {sink: 0.025, chair: 0.015, bench: 0.005, plant: 0.005}
    sink: {toilet: 0.025, bathtub: 0.04, washing_machine: 0.01}
    bathtub: {shower: 0.08, sink: 0.03, toilet: 0.01}
    shower: {bathtub: 0.1}
    washing_machine: {dishwasher: 0.1, sink: 0.015}
    dishwasher: {oven: 0.04, washing_machine: 0.08}
    plant: {lamp: 0.03}
    lamp: {plant: 0.03}
    teddy_bear: {plant: 0.04}
    vase: {plant: 0.075}
    tv_monitor: {monitor: 0.15, picture: 0.04, laptop: 0.015}
    monitor: {tv_monitor: 0.35, laptop: 0.025}
    laptop: {tv_monitor: 0.05, monitor: 0.1, keyboard: 0.02}
    picture: {tv_monitor: 0.04, mirror: 0.06, window: 0.04}
    window: {picture: 0.08, tv_monitor: 0.025, mirror: 0.04, door: 0.04}
    mirror: {picture: 0.1, tv_monitor: 0.04, window: 0.06}
    fireplace: {tv_monitor: 0.015, cabinet: 0.03}
    clock: {picture: 0.05}
    book: {picture: 0.03}
    cabinet: {chest_of_drawers: 0.1, dresser: 0.08, refrigerator: 0.02, door: 0.03}
    refrigerator: {cabinet: 0.08}
    door: {wardrobe: 0.05, cabinet: 0.04}
    wardrobe: {cabinet: 0.2}
    chest_of_drawers: {dresser: 0.25, cabinet: 0.1, nightstand: 0.05}
    dresser: {chest_of_drawers: 0.3, cabinet: 0.1}
    nightstand: {chest_of_drawers: 0.12, cabinet: 0.1, table: 0.05}
    tv_stand: {cabinet: 0.15, table: 0.05, counter: 0.04}
    bookshelf: {cabinet: 0.12}
    counter: {cabinet: 0.06, table: 0.05}
    microwave: {oven: 0.05}
    oven: {microwave: 0.025, dishwasher: 0.05}
    cushion: {pillow: 0.3}
    pillow: {cushion: 0.3}
    towel: {clothes: 0.1}
    clothes: {towel: 0.1}
    laundry_basket: {trash_can: 0.1, clothes: 0.05}
    trash_can: {laundry_basket: 0.06}

confidence:                  # normal, at most 1; boxes under floor are not reported; means at
                             #   near_m / far_m of detection
  correct: {mean: 0.55, far_mean: 0.42, std: 0.08}
                             # assumption: real G-DINO boxes of true objects score 0.35-0.6 indoors,
                             #   higher up close (anchor: "bed" 0.69 up close, ApexNav paper)
  confused: {mean: 0.28, std: 0.05}
                             # assumption: a weakly confusable look-alike mostly scores below the
                             #   box threshold (only strongly confusable ones are lifted above it)
  hallucinated: {mean: 0.35, std: 0.035}
                             # assumption: boxes on nothing barely pass the box threshold
  floor: 0.35                # anchor: VLFM's G-DINO box threshold 0.35 (detector output cut)
  confusable_lift: 1.0       # anchor: a strongly confusable instance scores like the label itself
                             #   (bed as "couch" at 0.90 from afar, ApexNav paper)
  persistence: 0.25          # calibrated (A5): a quarter of a box's score variance is fixed by
                             #   object and viewpoint, the rest varies frame to frame: single-frame
                             #   spikes are what multi-view fusion removes (VLFM 24-35% vs ApexNav
                             #   12-20% false-positive stops)

hallucination:
  rate_per_frame: 0.03       # calibrated (VLFM-style / frontier anchors): 0.03 boxes per frame, ~8%
                             #   of them above 0.4 (0.2% of frames; the issue's estimate was
                             #   0.5-1%). Per frame, not per label: G-DINO scores one caption
  min_side_px: 16            # assumption: false boxes from a small blob ...
  max_side_px: 160           # ... up to a quarter of the image width

mask:                        # SAM-style masks from the boxes
  erode_px: 1                # assumption: SAM masks of a good box are close to exact
  jitter_px: 1.0             # assumption: about a pixel of misregistration
  box_jitter: 0.04           # assumption: box edges off by ~4% of the side

itm:                         # simulated BLIP-2 ITM cosine, v2 (docs/perception.md, "ITM")
  base: 0.16                 # anchor: HM3D cosines 0.12-0.21 (ApexNav issue #18 spin log; VLFM
                             #   MP3D logs 0.122-0.212): a view with nothing related sits low in it
  class_spread: 0.010        # assumption: prompts of different classes differ by ~0.01 in level
                             #   (VLFM Fig. 3: 0.10 / 0.13 for bed); fixed per class and seed
  episode_std: 0.015         # assumption: per-episode level shift (lighting, scene style) of about
                             #   half the 0.024 within-spin std of ApexNav #18
  target_weight: 0.060       # anchor: the #18 spin spans 0.133-0.207 (0.074 in all), so the
                             #   target filling the view lifts by ~0.06 over the rest
  full_view_fraction: 0.10   # assumption: the lift saturates once the target covers 10% of the
                             #   image; V = sqrt(share / 0.10)
  edge_weight: 0.50          # assumption: an object at the image edge counts half (cos^2 profile,
                             #   as VLFM weights its value cone)
  lookalike_ratio: 0.50      # assumption: a look-alike (armchair for "sofa") lifts half as much as
                             #   the target itself (CLIP-like embeddings place them close)
  lookalike_min: 0.10         # assumption: only pairs the confusion table calls strong (mean
                             #   confusability >= 0.1 either way: armchair~sofa, monitor~tv)
  context:                   # co-occurrence of the world (sernav.vocabulary.cooccurrence), no
                             #   word similarity
    object_weight: 0.030     # assumption: a strongly co-occurring object filling the view (V = 1,
                             #   strength 1) lifts 0.03
    object_cap: 0.020        # assumption: objects add at most 0.02 in total (a third of the
                             #   target's typical lift)
    room_weight: 0.030       # assumption: a view of the target's typical room lifts ~0.03 (ApexNav
                             #   prompts the room name for this; decisions turn on 0.01-0.03 gaps)
  field:                     # anchor: the real cosine is deterministic per view, its error is tied
                             #   to the viewpoint and does not average out (LAVIS itc, max over 32
                             #   query tokens)
    std: 0.024               # anchor: ApexNav #18 spin std 0.024
    length_m: 1.0            # assumption: views a metre apart share their error (correlation 0.61)
    heading_deg: 45.0        # assumption: and so do views 45 deg apart (#18: step changes up to
                             #   0.047 per 30 deg turn)
    features: 64             # enough random Fourier features for a near-Gaussian field
  noise_std: 0.004           # assumption: small per-step jitter (rendering, JPEG) on top of the
                             #   fixed field

overrides:
  - detector: yolo
    categories: [chair, sofa, bed, toilet, tv_monitor, plant, sink, bench, laptop, dining_table,
                 refrigerator, oven, microwave, teddy_bear, vase, clock, book, keyboard, suitcase]
                             # the catalog categories that are COCO classes
    detection:
      miss_near: 0.05        # assumption: a closed-set detector trained on these classes misses
      miss_far: 0.40         #   about half as often as G-DINO ...
      near_m: 1.0
      far_m: 5.0
      miss_small: 0.45       #   ... and finds small instances more often
      full_area_px: 2500
    confidence:
      correct: {mean: 0.90, far_mean: 0.42, std: 0.10}
                             # assumption: YOLOv7 gives large near COCO objects 0.8-0.95;
                             #   far ones: calibrated (v3 step 2.2: 0.60 -> 0.42, the capped
                             #   secant toward hm3d-like's VLFM-style SR); VLFM's 0.8 cut then
                             #   keeps mostly near views
      confused: {mean: 0.10, std: 0.10}
                             # assumption: a weakly confusable look-alike mostly scores below
                             #   YOLO's output cut; strongly confusable ones are lifted
      hallucinated: {mean: 0.30, std: 0.08}
                             # assumption: YOLO's false boxes sit near its output cut
      floor: 0.25            # anchor: YOLOv7 confidence cut 0.25 in VLFM (NMS conf_thres)
      confusable_lift: 1.0   # as gdino: a strongly confusable instance scores like the class
      persistence: 0.25      # as gdino
    hallucination_rate_per_label: 0.002
                             # calibrated (frontier anchor): YOLO scores all 80 classes in every
                             #   frame, asked or not: 0.002 false boxes per class and frame on
                             #   empty background, mostly below 0.5
