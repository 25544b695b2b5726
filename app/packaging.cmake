# cmake --install layout and the Debian package (cpack -G DEB). Included from
# the top-level CMakeLists.txt so that CPackConfig.cmake lands in the build root.
#
#   bin/textr3mesh, bin/textr3mesh-cli
#   share/textr3mesh/default_config.json, share/textr3mesh/meshes/*.obj  (app::data_dir())
#   share/applications/textr3mesh.desktop, share/icons/hicolor/scalable/apps/textr3mesh.svg
#   share/man/man1/textr3mesh.1.gz, textr3mesh-cli.1.gz                 (help2man, when installed)
include(GNUInstallDirs)

# A prefix the install cannot write to: say so before the first file (the
# one-line, exit-2 form is scripts/install.sh).
install(CODE [[
  set(r3m_root "$ENV{DESTDIR}${CMAKE_INSTALL_PREFIX}")
  while(NOT EXISTS "${r3m_root}")
    get_filename_component(r3m_root "${r3m_root}" DIRECTORY)
  endwhile()
  execute_process(COMMAND test -w "${r3m_root}" RESULT_VARIABLE r3m_unwritable)
  if(r3m_unwritable)
    message(FATAL_ERROR "install prefix '$ENV{DESTDIR}${CMAKE_INSTALL_PREFIX}' is not writable ('${r3m_root}' takes no files); choose another --prefix or run as its owner")
  endif()
]])

install(TARGETS textr3mesh-cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(TARGET textr3mesh)
  install(TARGETS textr3mesh RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  install(FILES assets/desktop/textr3mesh.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications)
  install(FILES assets/desktop/textr3mesh.svg DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps)
endif()
install(FILES assets/default_config.json DESTINATION ${CMAKE_INSTALL_DATADIR}/textr3mesh)
install(DIRECTORY assets/meshes DESTINATION ${CMAKE_INSTALL_DATADIR}/textr3mesh FILES_MATCHING PATTERN "*.obj")

# Man pages: each executable's --help and --version through help2man.
find_program(R3M_HELP2MAN help2man)
if(R3M_HELP2MAN)
  set(r3m_man_pages "")
  set(r3m_man_name_textr3mesh "stylize 3D meshes from text, live (viewer)")
  set(r3m_man_name_textr3mesh-cli "stylize 3D meshes from text, headless")
  set(r3m_man_help_textr3mesh --help)
  set(r3m_man_help_textr3mesh-cli --help-all)  # every subcommand
  foreach(exe textr3mesh textr3mesh-cli)
    if(NOT TARGET ${exe})
      continue()
    endif()
    set(page "${PROJECT_BINARY_DIR}/man/${exe}.1")
    add_custom_command(OUTPUT "${page}.gz"
      COMMAND ${CMAKE_COMMAND} -E make_directory "${PROJECT_BINARY_DIR}/man"
      COMMAND ${R3M_HELP2MAN} --no-info --no-discard-stderr --section=1 --name "${r3m_man_name_${exe}}"
              "--help-option=${r3m_man_help_${exe}}"
              --output "${page}" "$<TARGET_FILE:${exe}>"
      COMMAND gzip -9nf "${page}"
      DEPENDS ${exe} VERBATIM)
    list(APPEND r3m_man_pages "${page}.gz")
  endforeach()
  add_custom_target(r3m_man_pages ALL DEPENDS ${r3m_man_pages})
  install(FILES ${r3m_man_pages} DESTINATION ${CMAKE_INSTALL_MANDIR}/man1)
else()
  message(STATUS "help2man not found: no man pages (scripts/install-deps.sh installs it)")
endif()

# The .deb: Depends from the binaries' shared libraries (dpkg-shlibdeps),
# plus what is loaded at run time rather than linked: OpenBLAS (libtorch on
# the reference BLAS is ~30x slower), and Mesa's GL for the viewer's window.
set(CPACK_PACKAGE_NAME textr3mesh)
set(CPACK_PACKAGE_VENDOR "TextR3Mesh")
set(CPACK_PACKAGE_CONTACT "TextR3Mesh maintainers <textr3mesh@localhost>")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY "Stylize 3D meshes from text (CLIP-guided neural style field with remeshing)")
set(CPACK_PACKAGE_INSTALL_DIRECTORY textr3mesh)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # textr3mesh_<version>_<arch>.deb
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_STRIP_FILES ON)
set(CPACK_DEBIAN_PACKAGE_SECTION graphics)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_DEPENDS "libopenblas0-openmp | libopenblas0-pthread, libgl1, libglx-mesa0, libgl1-mesa-dri")
set(CPACK_GENERATOR DEB)
include(CPack)
