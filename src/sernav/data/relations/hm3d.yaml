# SER-Nav default relation set for the hm3d goal vocabulary (6 targets).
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
vocabulary: hm3d
targets:
  chair:
    synonyms: []
    context: {dining_table: 1.0, table: 0.8, desk: 0.6, coffee_table: 0.3, bookshelf: 0.3, rug: 0.3}
    distractors: [armchair, office_chair, stool, bench, sofa]
  bed:
    synonyms: []
    context: {nightstand: 1.0, pillow: 0.9, wardrobe: 0.7, dresser: 0.6, chest_of_drawers: 0.6,
              lamp: 0.5, clothes: 0.4, mirror: 0.3, rug: 0.3}
    distractors: [sofa, bench, dining_table, table]
  plant:
    synonyms: []
    context: {window: 0.7, sofa: 0.4, coffee_table: 0.4, table: 0.3, bookshelf: 0.3, armchair: 0.3}
    distractors: [lamp, vase, teddy_bear]
  toilet:
    synonyms: []
    context: {sink: 1.0, bathtub: 0.7, shower: 0.7, towel: 0.7, trash_can: 0.4, mirror: 0.4}
    distractors: [chair, stool, bench, washing_machine]
  tv_monitor:
    synonyms: []
    context: {tv_stand: 1.0, sofa: 0.7, coffee_table: 0.6, armchair: 0.4, rug: 0.3}
    distractors: [monitor, laptop, picture, window, mirror]
  sofa:
    synonyms: []
    context: {coffee_table: 1.0, cushion: 0.8, tv_monitor: 0.6, tv_stand: 0.6, rug: 0.5, lamp: 0.4,
              fireplace: 0.3, picture: 0.3, plant: 0.3}
    distractors: [armchair, seating, bench, bed, chair]
