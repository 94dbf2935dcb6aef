threads: 2
motion_model: none
preprocess: {min_range: 1, max_range: 50, voxel: {n_desired: 500, adaptive: false}}
scan_to_map: {residual: gicp, robust_loss: huber, robust_scale: 0.3}
