# locus::io — scan file readers (KITTI .bin, 3-float .bin, PCD, PLY), PointCloud <-> MRPT points map
# conversions, and constant-memory rawlog streaming (RawlogReader / RawlogWriter).
locus_add_module(NAME io
  SOURCES src/ReaderDetail.cpp src/BinReaders.cpp src/PcdReader.cpp src/PlyReader.cpp
          src/ReadCloud.cpp src/PointsMapConversion.cpp src/GzInputStream.cpp
          src/CheckedObjectRead.cpp
          src/RawlogReader.cpp src/RawlogWriter.cpp src/SequenceFiles.cpp src/RunOutputsMrpt.cpp
          src/ActionOdometry.cpp
  DEPENDS locus::common mrpt::maps mrpt::obs mrpt::io mrpt::serialization)
# zlib: the rawlog reader's own gz stream reports truncation (MRPT's CFileGZInputStream does not).
target_link_libraries(locus_io PRIVATE z)
