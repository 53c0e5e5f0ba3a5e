find_package(Eigen3 REQUIRED NO_MODULE)
find_package(OpenMesh REQUIRED)
pkg_check_modules(ENC_AV REQUIRED IMPORTED_TARGET libavcodec libavutil)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
find_package(Threads REQUIRED)

# Container writer: depends only on libdec's format headers and libzstd (tests use it without the encoder).
file(GLOB GIV_WRITER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/writer/*.cpp)
add_library(giv_writer STATIC ${GIV_WRITER_SOURCES})
target_include_directories(giv_writer PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/src/writer>
                                             $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/libdec/src>)
target_link_libraries(giv_writer PUBLIC giv_dec_static PkgConfig::ZSTD)

file(GLOB GIV_ENC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(giv_enc STATIC ${GIV_ENC_SOURCES})
target_include_directories(giv_enc PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
                                   PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(giv_enc PUBLIC giv_writer giv_dec_static Eigen3::Eigen PkgConfig::ENC_AV Threads::Threads
  OpenMeshCore)
target_compile_definitions(giv_enc PUBLIC _USE_MATH_DEFINES)
add_library(giv::enc ALIAS giv_enc)
set_target_properties(giv_enc PROPERTIES OUTPUT_NAME giv_enc EXPORT_NAME enc)
set_target_properties(giv_writer PROPERTIES EXPORT_NAME writer)

# Installed as the package's `enc` component (find_package(giv COMPONENTS enc)): a player that only
# decodes never needs the encoder's dependencies.
install(TARGETS giv_enc giv_writer EXPORT givEncTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(FILES ${CMAKE_CURRENT_SOURCE_DIR}/include/giv/encoder.hpp ${CMAKE_CURRENT_SOURCE_DIR}/include/giv/mesh.hpp
              ${CMAKE_CURRENT_SOURCE_DIR}/include/giv/status.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/giv)
install(EXPORT givEncTargets NAMESPACE giv:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/giv)

# The public header must stand alone (libenc/include and Eigen only: a consumer's include path). It
# is compiled from a copy of include/ in the build tree, so a relative path back into the sources
# fails too.
file(GLOB GIV_ENC_PUBLIC_HEADERS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/include/giv/*.hpp)
set(GIV_ENC_HEADER_COPY ${CMAKE_CURRENT_BINARY_DIR}/public_include)
add_custom_command(OUTPUT ${GIV_ENC_HEADER_COPY}/stamp
                   COMMAND ${CMAKE_COMMAND} -E rm -rf ${GIV_ENC_HEADER_COPY}
                   COMMAND ${CMAKE_COMMAND} -E copy_directory ${CMAKE_CURRENT_SOURCE_DIR}/include ${GIV_ENC_HEADER_COPY}
                   COMMAND ${CMAKE_COMMAND} -E copy ${CMAKE_CURRENT_SOURCE_DIR}/public_header_check.cpp ${GIV_ENC_HEADER_COPY}/
                   COMMAND ${CMAKE_COMMAND} -E touch ${GIV_ENC_HEADER_COPY}/stamp
                   DEPENDS ${GIV_ENC_PUBLIC_HEADERS} ${CMAKE_CURRENT_SOURCE_DIR}/public_header_check.cpp
                   COMMENT "Copying libenc's public headers for the stand-alone check")
set_source_files_properties(${GIV_ENC_HEADER_COPY}/public_header_check.cpp PROPERTIES GENERATED TRUE
                            OBJECT_DEPENDS ${GIV_ENC_HEADER_COPY}/stamp)
add_library(giv_enc_header_check OBJECT ${GIV_ENC_HEADER_COPY}/public_header_check.cpp)
target_include_directories(giv_enc_header_check PRIVATE ${GIV_ENC_HEADER_COPY})
target_link_libraries(giv_enc_header_check PRIVATE Eigen3::Eigen)
