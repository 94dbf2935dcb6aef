# locus::viz — seeing results without Python or a display: off-screen map snapshots
# (mrpt::opengl::CFBORender over EGL), line plots and top-down trajectory plots drawn with MRPT CImage
# primitives, the stats-CSV reader, the Markdown/HTML run report, and map re-assembly from a rawlog.
locus_add_module(NAME viz
  SOURCES src/Colormap.cpp src/ViewCamera.cpp src/Overlay.cpp src/OffscreenContext.cpp
          src/Snapshot.cpp src/Plot.cpp src/StatsCsv.cpp src/RunPlots.cpp src/RunReport.cpp
          src/MapAssembly.cpp
  DEPENDS locus::common locus::io locus::eval locus::preprocess locus::odometry
          mrpt::opengl mrpt::img)
# OffscreenContext.cpp calls EGL and GL directly (context switching, pixel pack alignment); the
# same GLVND libraries MRPT's OpenGL module links (Debian: libegl-dev, libopengl-dev).
target_link_libraries(locus_viz PRIVATE EGL OpenGL)
