# lvba run on a FAST-LIVO2 recording (`--format fastlivo2`, detected automatically).
# Handheld or vehicle rigs at walking speed: keyframes every 0.2 m / 2 deg (loader defaults).
lidar:
  max_range: 50            # solid-state (Livox) returns thin out beyond this
  min_range: 0.5
visual:
  window: 3
evaluation:
  voxel_size: 0.05
