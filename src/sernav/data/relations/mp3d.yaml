# SER-Nav default relation set for the mp3d goal vocabulary (21 targets).
#
# Written once by hand on 2026-12-12, from common knowledge of household interiors, before
# any evaluation was run. RULE: this file is never tuned on results -- no entry is added,
# removed or re-weighted after looking at any evaluation; a different set is a new file.
# It is derived from neither the object catalog's room priors nor its placement groups (the
# simulator's world knowledge must stay independent of the agent's relations); only the
# catalog's category NAMES are used, because a detector query label is a catalog category.
# The entries of targets shared by hm3d.yaml and mp3d.yaml are identical.
#
# Per target (docs/relations.md):
#   synonyms     categories the task also accepts as this goal. None here: the catalog names
#                every goal category once and an episode's goal is exactly that category.
#   context      categories that usually stand within a few metres of the target, with a
#                weight in (0, 1]: 1.0 nearly always there, 0.5 often, 0.3 sometimes.
#   distractors  categories a detector readily mistakes for the target (look-alikes).
# One role per category and target. A category that shares the target's room and also looks
# somewhat like it is context (sink, bathtub for toilet: inhibiting them would inhibit the
# target's own room); only a look-alike of the same shape and use (armchair for sofa, stool
# for chair, monitor for tv_monitor) or one found mostly elsewhere is a distractor.
version: 1
vocabulary: mp3d
targets:
  chair:
    synonyms: []
    context: {dining_table: 1.0, table: 0.8, desk: 0.6, coffee_table: 0.3, bookshelf: 0.3, rug: 0.3}
    distractors: [armchair, office_chair, stool, bench, sofa]
  table:
    synonyms: []
    context: {chair: 1.0, lamp: 0.3, vase: 0.3, book: 0.3, plant: 0.3, rug: 0.3}
    distractors: [dining_table, coffee_table, desk, counter]
  picture:
    synonyms: []
    context: {sofa: 0.6, bed: 0.5, fireplace: 0.5, dining_table: 0.4, lamp: 0.3, clock: 0.3}
    distractors: [window, mirror, tv_monitor, monitor]
  cabinet:
    synonyms: []
    context: {counter: 0.9, sink: 0.6, oven: 0.5, dishwasher: 0.5, microwave: 0.4}
    distractors: [chest_of_drawers, dresser, wardrobe, nightstand, refrigerator, door]
  cushion:
    synonyms: []
    context: {sofa: 1.0, armchair: 0.7, seating: 0.5, bed: 0.4, coffee_table: 0.3, rug: 0.3}
    distractors: [pillow, teddy_bear, ottoman]
  sofa:
    synonyms: []
    context: {coffee_table: 1.0, cushion: 0.8, tv_monitor: 0.6, tv_stand: 0.6, rug: 0.5, lamp: 0.4,
              fireplace: 0.3, picture: 0.3, plant: 0.3}
    distractors: [armchair, seating, bench, bed, chair]
  bed:
    synonyms: []
    context: {nightstand: 1.0, pillow: 0.9, wardrobe: 0.7, dresser: 0.6, chest_of_drawers: 0.6,
              lamp: 0.5, clothes: 0.4, mirror: 0.3, rug: 0.3}
    distractors: [sofa, bench, dining_table, table]
  chest_of_drawers:
    synonyms: []
    context: {bed: 0.7, wardrobe: 0.5, mirror: 0.5, clothes: 0.4, lamp: 0.3}
    distractors: [dresser, cabinet, nightstand, tv_stand]
  plant:
    synonyms: []
    context: {window: 0.7, sofa: 0.4, coffee_table: 0.4, table: 0.3, bookshelf: 0.3, armchair: 0.3}
    distractors: [lamp, vase, teddy_bear]
  sink:
    synonyms: []
    context: {counter: 1.0, mirror: 0.7, toilet: 0.6, towel: 0.6, dishwasher: 0.5, shower: 0.3,
              oven: 0.3, refrigerator: 0.3}
    distractors: [bathtub, washing_machine]
  toilet:
    synonyms: []
    context: {sink: 1.0, bathtub: 0.7, shower: 0.7, towel: 0.7, trash_can: 0.4, mirror: 0.4}
    distractors: [chair, stool, bench, washing_machine]
  stool:
    synonyms: []
    context: {counter: 1.0, piano: 0.5, table: 0.4, desk: 0.3}
    distractors: [chair, office_chair, ottoman, bench, trash_can]
  towel:
    synonyms: []
    context: {bathtub: 0.9, shower: 0.9, sink: 0.8, toilet: 0.6, radiator: 0.4, laundry_basket: 0.4,
              washing_machine: 0.3, mirror: 0.3}
    distractors: [clothes, rug, pillow]
  tv_monitor:
    synonyms: []
    context: {tv_stand: 1.0, sofa: 0.7, coffee_table: 0.6, armchair: 0.4, rug: 0.3}
    distractors: [monitor, laptop, picture, window, mirror]
  shower:
    synonyms: []
    context: {towel: 0.8, toilet: 0.7, sink: 0.7, bathtub: 0.6, mirror: 0.4}
    distractors: [door, window, wardrobe]
  bathtub:
    synonyms: []
    context: {toilet: 0.8, towel: 0.8, sink: 0.7, shower: 0.6, mirror: 0.3}
    distractors: [sofa, bench, washing_machine]
  counter:
    synonyms: []
    context: {sink: 0.9, oven: 0.8, refrigerator: 0.7, microwave: 0.7, dishwasher: 0.6,
              cabinet: 0.6, stool: 0.4}
    distractors: [table, dining_table, desk, dresser]
  fireplace:
    synonyms: []
    context: {sofa: 0.7, armchair: 0.6, coffee_table: 0.5, rug: 0.5, picture: 0.4, tv_monitor: 0.3,
              clock: 0.3}
    distractors: [oven, radiator, tv_stand, cabinet]
  gym_equipment:
    synonyms: []
    context: {mirror: 0.5, towel: 0.4, tv_monitor: 0.3, rug: 0.3}
    distractors: [bench, chair, office_chair, ottoman]
  seating:
    synonyms: []
    context: {cushion: 0.6, dining_table: 0.5, table: 0.5, coffee_table: 0.5, window: 0.4, rug: 0.3}
    distractors: [sofa, bench, armchair, chair, ottoman]
  clothes:
    synonyms: []
    context: {wardrobe: 1.0, laundry_basket: 0.8, bed: 0.6, dresser: 0.6, chest_of_drawers: 0.6,
              washing_machine: 0.5, suitcase: 0.4, mirror: 0.3}
    distractors: [towel, pillow, cushion, rug]
