# mp3d-like: embedded ObjectNav dataset with MP3D's 21 goal categories.
# MP3D houses are larger (about 23 rooms per scene); the same generator ranges are used here.
# success_distance 0.2 m is the paper's (and ApexNav's) setting; habitat-lab's default is 0.1.
name: mp3d-like
vocabulary: mp3d
seed: 200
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
