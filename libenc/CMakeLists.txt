find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED)
pkg_check_modules(ENC_AV REQUIRED IMPORTED_TARGET libavcodec libavutil)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
find_package(Threads REQUIRED)

# Container writer: depends only on libdec's format headers and libzstd (tests use it without the encoder).
file(GLOB GIV_WRITER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/writer/*.cpp)
add_library(giv_writer STATIC ${GIV_WRITER_SOURCES})
target_include_directories(giv_writer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src/writer ${PROJECT_SOURCE_DIR}/libdec/src)
target_link_libraries(giv_writer PUBLIC giv_dec_static PkgConfig::ZSTD)

file(GLOB GIV_ENC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(giv_enc STATIC ${GIV_ENC_SOURCES})
target_include_directories(giv_enc PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(giv_enc PUBLIC giv_writer giv_dec_static Eigen3::Eigen PkgConfig::ENC_AV Threads::Threads
  OpenMeshCore)
target_compile_definitions(giv_enc PUBLIC _USE_MATH_DEFINES)
add_library(giv::enc ALIAS giv_enc)

# The public header must stand alone (libenc/include and Eigen only): a consumer's include path.
add_library(giv_enc_header_check OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/public_header_check.cpp)
target_include_directories(giv_enc_header_check PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(giv_enc_header_check PRIVATE Eigen3::Eigen)
