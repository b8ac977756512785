# scene: the Scene (SoA particles relative to a double origin), its loaders (csv, ply, lammps
# dump and data, xyz, gro, pdb and mmcif), series of timesteps and their index, writers, generators and statistics. The first stage of the data's path.
add_library(vicinity_scene STATIC
  ColumnNames.cpp
  Crop.cpp
  Duplicates.cpp
  CsvLoader.cpp
  ElementMasses.cpp
  ElementRadii.cpp
  FileReader.cpp
  Generators.cpp
  GroLoader.cpp
  LammpsAtomStyles.cpp
  LammpsDataLoader.cpp
  LammpsLoader.cpp
  Loader.cpp
  OverlapCheck.cpp
  PdbLoader.cpp
  PlyLoader.cpp
  RadiusEstimate.cpp
  RadiusTable.cpp
  Scene.cpp
  SceneBuilder.cpp
  SceneHash.cpp
  SceneStats.cpp
  SceneWriter.cpp
  Series.cpp
  SeriesFiles.cpp
  SeriesGenerator.cpp
  SeriesIndex.cpp
  StepScanner.cpp
  XyzLoader.cpp)
target_link_libraries(vicinity_scene PUBLIC vicinity_base vicinity_math)
# PDB / mmCIF: gemmi (gemmi-dev) and the PEGTL its CIF parser uses (tao-pegtl-dev), both header-only.
find_path(GEMMI_INCLUDE_DIR gemmi/mmread.hpp REQUIRED)
find_path(PEGTL_INCLUDE_DIR tao/pegtl.hpp REQUIRED)
target_include_directories(vicinity_scene SYSTEM PRIVATE ${GEMMI_INCLUDE_DIR} ${PEGTL_INCLUDE_DIR})

if(VICINITY_TESTS)
  vicinity_add_test(scene_tests
    SOURCES
      CsvLoader_test.cpp
      Crop_test.cpp
      Duplicates_test.cpp
      FileReader_test.cpp
      Generators_test.cpp
      GroLoader_test.cpp
      LammpsDataLoader_test.cpp
      LammpsLoader_test.cpp
      LoaderRobustness_test.cpp
      OverlapCheck_test.cpp
      PdbLoader_test.cpp
      PlyLoader_test.cpp
      RadiusEstimate_test.cpp
      RadiusTable_test.cpp
      SceneBuilder_test.cpp
      Series_test.cpp
      SharedData_test.cpp
      XyzLoader_test.cpp
    LIBS vicinity_scene)
endif()
