# hm3d-like: embedded ObjectNav dataset with HM3D's six goal categories.
# House sizes follow HM3D (about 112 m^2 navigable on average; 60-250 m^2 here, 4-12 rooms).
# success_distance 0.2 m is the paper's (and ApexNav's) setting; habitat-lab's default is 0.1.
name: hm3d-like
vocabulary: hm3d
seed: 100
success_distance: 0.2
houses:
  area_range_m2: [60, 250]
  room_count_range: [4, 12]
splits:
  val:
    num_houses: 100
    episodes_per_house: 10
  val-mini:
    num_houses: 10
    episodes_per_house: 6
