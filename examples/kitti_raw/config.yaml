# lvba run on KITTI raw (colour camera 2, Velodyne HDL-64, OXTS poses as the front-end).
# Only keys that differ from the defaults; `lvba default-config` lists all.
lidar:
  max_range: 60            # HDL-64 returns beyond 60 m are sparse and noisy
  min_range: 2.5           # the car itself and the roof rack
visual:
  pyramid_levels: 4        # 1242x375: four levels keep the top level wide enough (155x46)
evaluation:
  voxel_size: 0.05
