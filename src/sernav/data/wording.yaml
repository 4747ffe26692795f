# How the simulated detector and image-text scorer respond to a goal given as a phrase that
# is not a category's canonical name (sernav/perception/simulated/wording.py). A category's
# canonical name takes the noise profile's own path: nothing here touches it.
# Every number and its source: docs/perception.md, "Goals given as phrases".
version: 2                   # v1: recall 0.85, confidence drop 0.06 (by hand, failed the ovon-like
                             #   check); v2: look-alikes inherited, penalties re-set (below)
# Cosine (all-MiniLM-L6-v2) between a phrase and a category's canonical name from which on
# the phrase is a synonym of it: the lower end of HM3D-OVON's val-seen-synonyms range.
synonym_floor: 0.68
# The two detection penalties together make a synonym at the floor lose ~15 % of its
# detections at VLFM-style's cut (O2); v1 gave 15 % to each mechanism and lost 32 % on
# ovon-like's probes (recall ratio 0.68 against the 0.886 that 1 - 0.15 t intends). Set on the
# probe views of 36 val-seen / val-seen-synonyms episodes (frontier and VLFM-style
# calibration only): ratio 0.854 (docs/perception.md, "Calibration check on ovon-like").
detection:
  # Detection probability of the named category's instances, as a share of the canonical
  # name's, at the synonym floor (1 at cosine 1, linear between): a small part of the loss.
  recall_at_floor: 0.95
  # Confidence mean lost at the synonym floor (0 at cosine 1, linear between): most of the
  # loss, as a weaker prompt lowers G-DINO's scores and the far, low-scoring boxes fall
  # under the agent's cut.
  confidence_drop_at_floor: 0.03
related:
  # Other categories with at least this cosine to the phrase answer it as a look-alike.
  floor: 0.6
  # Their confusability at cosine 1 (linear from 0 at the floor).
  confusability_at_one: 0.3
itm:
  # Lift of the named category in view, as a share of the canonical name's, at the floor.
  target_ratio_at_floor: 0.85
