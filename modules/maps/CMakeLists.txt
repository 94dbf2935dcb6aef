# locus::maps — sliding-window local maps of points with normals (LOCUS 2.0 Sec. III-D): bounded
# memory, registration targets that never block on a rebuild.
locus_add_module(NAME maps
  SOURCES src/LocalMap.cpp src/DoubleBufferedMap.cpp src/MapSnapshot.cpp
  DEPENDS locus::common locus::registration Threads::Threads)
