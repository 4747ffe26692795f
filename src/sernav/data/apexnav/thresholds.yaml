# ApexNav-style per-category commitment thresholds: the agent commits to an object only when
# its fused target confidence c_0 reaches the threshold of the goal category (and the target
# was detected at least twice, see sernav.policy.apexnav).
#
# Source: ApexNav (Robotics-STAR-Lab/ApexNav, read at main@49cb64b), files
# llm/answers/llm_answer_hm3d.txt and llm/answers/llm_answer_mp3d.txt: per goal category an
# LLM answered [confusable classes..., confidence threshold, room]; the numbers below are the
# thresholds of those answers, copied as facts (no code), never tuned on our results.
# ApexNav names -> our catalog names: couch -> sofa, tv -> tv_monitor, potted plant -> plant,
# "table or dining table or coffee table or desk" -> table, "picture or framed photograph" ->
# picture, gym equipment -> gym_equipment. ApexNav's 21 MP3D answers match the 21 MP3D goals
# one to one; the two left over, pillow and nightstand, are its names for cushion and
# chest_of_drawers. ApexNav's users report that the shipped values differ from the paper's
# (ApexNav issue #40); these are the shipped ones.
version: 1
vocabularies:
  hm3d:
    chair: 0.50
    bed: 0.65
    plant: 0.40
    toilet: 0.45
    tv_monitor: 0.45
    sofa: 0.60
  mp3d:
    chair: 0.30
    table: 0.30
    picture: 0.27
    cabinet: 0.32
    cushion: 0.25            # ApexNav "pillow"
    sofa: 0.34
    bed: 0.35
    chest_of_drawers: 0.32   # ApexNav "nightstand"
    plant: 0.25
    sink: 0.27
    toilet: 0.27
    stool: 0.28
    towel: 0.25
    tv_monitor: 0.27
    shower: 0.25
    bathtub: 0.30
    counter: 0.30
    fireplace: 0.30
    gym_equipment: 0.28
    seating: 0.30
    clothes: 0.27
