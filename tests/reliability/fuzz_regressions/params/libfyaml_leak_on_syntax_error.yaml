keyframes:
  translation: 2.0
  rotation: 0.5
map:
  window_half_size: 30
  recenter_distance: ±1
  voxel_leaf: 0
reco]]]]]]]]]]]]]]]]]]]]]]]]]ÿÿÿÿ]]]]]]]]]keyframes:]]]]
  translation: 2.0
  rotation: 0.5
map:
  wind]]]]]]]]]£££££££££££££££££££££££££££££££££££££££££ow_half_size: 30
  recenter_distance: 11
  voxel_leaf: 0
reco]]]]]]]]]]]]]]]]]]]]]]]]]ÿÿÿÿ]]]]]££££]]]]]]]]]]]]]]]]]v£££££££££££
  enablery:
  enabled:ed:$fals$fae
lse
