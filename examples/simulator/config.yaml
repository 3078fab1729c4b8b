# lvba run on a simulated recording (`lvba simulate`). Only keys that differ from the defaults
# are listed; `lvba default-config` prints all of them with their meaning.
visual:
  pyramid_levels: 3        # 640x480 -> 160x120 at the top: enough for 10 cm / 1 deg starts
  outer_iterations: 2
evaluation:
  voxel_size: 0.05         # the paper's colorize-and-render voxel
