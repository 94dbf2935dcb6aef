# locus::eval — trajectory association by timestamp, alignment (origin / SE(3) / Sim(3) Umeyama),
# absolute pose error and KITTI-style relative (drift) error, JSON and table reports.
locus_add_module(NAME eval
  SOURCES src/Association.cpp src/Umeyama.cpp src/Alignment.cpp src/Metrics.cpp src/Evaluate.cpp
          src/Report.cpp
  DEPENDS locus::common)
