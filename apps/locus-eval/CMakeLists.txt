# locus-eval: APE / relative error of an estimated TUM trajectory against a reference.
if(NOT TARGET mrpt::tclap)
  find_package(mrpt-tclap REQUIRED)  # header-only TCLAP shipped with MRPT
endif()
locus_add_app(NAME locus-eval SOURCES main.cpp DEPENDS locus::eval locus::viz mrpt::tclap)
