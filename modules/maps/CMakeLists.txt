# locus::maps — sliding-window local maps of points with normals (LOCUS 2.0 Sec. III-D): bounded
# memory, registration targets. Three structures behind the pipeline's interface (LocalMap,
# makeLocalMap), plus searches/removals/introspection for tests and benchmarks (MapInspection,
# makeInspectableMap): double-buffered k-d tree with background rebuild ("mto"), incremental k-d
# tree (ikd-tree), voxel hash map (KISS-ICP). WholeRunMap: the whole run thinned on a voxel grid
# (an output, bounded by max_points). locus::preprocess: the normals refined from the map's own
# neighbourhoods (refineNormalsK) use its NormalEstimator.
locus_add_module(NAME maps
  SOURCES src/LocalMap.cpp src/MapSnapshot.cpp src/DoubleBufferedMap.cpp src/IncrementalKdTree.cpp
          src/IncrementalKdTreeMap.cpp src/VoxelHashMap.cpp src/WholeRunMap.cpp
  DEPENDS locus::common locus::registration locus::preprocess nanoflann::nanoflann Threads::Threads)
