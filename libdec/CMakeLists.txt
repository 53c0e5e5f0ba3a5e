# libdec: C++17 and the standard library only. Nothing else may be linked here.
file(GLOB GIV_DEC_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/src/*.cpp)
add_library(giv_dec_obj OBJECT ${GIV_DEC_SOURCES})
target_include_directories(giv_dec_obj PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
# Reconstruction is normative and exact: no fused multiply-add contraction, hidden symbols.
target_compile_options(giv_dec_obj PRIVATE -ffp-contract=off -fvisibility=hidden -fvisibility-inlines-hidden)
target_compile_definitions(giv_dec_obj PRIVATE GIV_DEC_BUILDING)

add_library(giv_dec_static STATIC $<TARGET_OBJECTS:giv_dec_obj>)
target_include_directories(giv_dec_static PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_definitions(giv_dec_static INTERFACE GIV_DEC_STATIC)
set_target_properties(giv_dec_static PROPERTIES OUTPUT_NAME giv_dec EXPORT_NAME dec_static)

add_library(giv_dec_shared SHARED $<TARGET_OBJECTS:giv_dec_obj>)
target_include_directories(giv_dec_shared PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
set_target_properties(giv_dec_shared PROPERTIES OUTPUT_NAME giv_dec EXPORT_NAME dec_shared
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR})
target_link_options(giv_dec_shared PRIVATE -Wl,--no-undefined)

add_library(giv::dec ALIAS giv_dec_static)
add_library(giv::dec_static ALIAS giv_dec_static)
add_library(giv::dec_shared ALIAS giv_dec_shared)

install(TARGETS giv_dec_static giv_dec_shared EXPORT givTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY include/giv DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(EXPORT givTargets NAMESPACE giv:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/giv)
include(CMakePackageConfigHelpers)
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/givConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/givConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/giv)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/givConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/givConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/givConfigVersion.cmake
  DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/giv)
# Relocatable: the prefix is found from the .pc file's own place, so `cmake --install --prefix P`
# (or copying the tree) gives a working file wherever it lands.
file(RELATIVE_PATH GIV_PC_TO_PREFIX /prefix/${CMAKE_INSTALL_LIBDIR}/pkgconfig /prefix)
string(REGEX REPLACE "/$" "" GIV_PC_TO_PREFIX "${GIV_PC_TO_PREFIX}")
configure_file(${PROJECT_SOURCE_DIR}/cmake/giv_dec.pc.in ${CMAKE_CURRENT_BINARY_DIR}/giv_dec.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/giv_dec.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)

# Optional adapter: drives libavcodec's H.264 decoder. The core target above never links it.
if(GIV_BUILD_AVCODEC_ADAPTER AND PKG_CONFIG_FOUND)
  pkg_check_modules(AVCODEC IMPORTED_TARGET libavcodec libavutil)
  if(AVCODEC_FOUND)
    file(GLOB GIV_ADAPTER_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/adapter/*.cpp)
    add_library(giv_dec_avcodec STATIC ${GIV_ADAPTER_SOURCES})
    target_include_directories(giv_dec_avcodec PUBLIC
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/adapter>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(giv_dec_avcodec PUBLIC giv_dec_static PkgConfig::AVCODEC)
    add_library(giv::dec_avcodec ALIAS giv_dec_avcodec)
    # Installed too, so that a player such as examples/player.c builds against the package:
    # find_package(giv COMPONENTS avcodec) -> giv::dec_avcodec.
    set_target_properties(giv_dec_avcodec PROPERTIES EXPORT_NAME dec_avcodec)
    install(TARGETS giv_dec_avcodec EXPORT givAvcodecTargets
      ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
    install(FILES adapter/giv_dec_avcodec.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
    install(EXPORT givAvcodecTargets NAMESPACE giv:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/giv)
  endif()
endif()
