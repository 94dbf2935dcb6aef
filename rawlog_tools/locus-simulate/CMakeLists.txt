# locus-simulate: deterministic synthetic underground runs (rawlog + exact ground truth TUM).
if(NOT TARGET mrpt::tclap)
  find_package(mrpt-tclap REQUIRED)  # header-only TCLAP shipped with MRPT
endif()
locus_add_app(NAME locus-simulate SOURCES locus-simulate.cpp
  DEPENDS locus::simulation locus::io mrpt::tclap)
