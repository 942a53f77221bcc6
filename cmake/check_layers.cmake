cmake_minimum_required(VERSION 3.20)
# The layer check: every project include in a folder must point at that folder
# or at a layer below it. Run by the build (target specula_layers) and by CTest.
#   cmake -DROOT=<source dir> [-DSTAMP=<file>] -P check_layers.cmake
# Exits non-zero, naming the file and the include, on any upward include, on
# a UI header inside the engine, or on an OSG header in (or reached through a
# project include of) a header the tracer compiles against.
if(NOT ROOT)
  message(FATAL_ERROR "check_layers: pass -DROOT=<source dir>")
endif()

# folder -> the include prefixes it may use (its own folder is always allowed).
set(ENGINE core/base core/texture core/scene core/accel core/render core/inspect)
set(ALLOW_core/base "")
set(ALLOW_core/texture core/base)
set(ALLOW_core/scene core/base core/texture)
set(ALLOW_core/accel core/base core/texture core/scene)
set(ALLOW_core/render core/base core/texture core/scene core/accel)
set(ALLOW_core/inspect core/base core/texture core/scene core/accel core/render)
set(ALLOW_eval ${ENGINE})
# dist/: the runs over MPI ranks, beside eval/ (docs/design.md); only the CLI uses it.
set(ALLOW_dist ${ENGINE} eval)
# glview/: OSG's own GL pipeline offscreen (the GL reference image), beside
# the engine; it may include GL and osgViewer, the engine may not include it.
set(ALLOW_glview ${ENGINE})
set(ALLOW_app/cli ${ENGINE} eval dist glview)
# The workbench may use the CLI's argument parser (its own command line) and,
# in workbench.cpp only, the panels it lays out.
set(ALLOW_app/gui ${ENGINE} eval glview app/cli/args.h)
set(ALLOW_panels ${ENGINE} eval app/gui)
set(ALLOW_bench ${ENGINE} eval)
# The Python module is a front end beside the CLI: the engine and eval, no CLI or GUI code.
set(ALLOW_python/src ${ENGINE} eval)
set(FOLDERS core/base core/texture core/scene core/accel core/render core/inspect eval dist glview app/cli app/gui panels bench
    python/src)

# The headers the tracer compiles against hold plain data: no OSG header,
# directly or through a project header (which must then be one of these).
# OSG stays in the loader, extraction and the graph checks (core/scene), the
# texture conversion (core/texture/texture_convert.h) and the OSG
# accelerator (core/accel/osg_accel.h), and in any .cpp file.
set(OSG_FREE_FOLDERS core/base core/render core/inspect)
set(OSG_FREE_HEADERS core/texture/texture.h core/texture/mip.h core/scene/scene.h core/scene/extract_options.h
    core/scene/home_camera.h core/accel/accelerator.h)
set(osgFree ${OSG_FREE_HEADERS})
foreach(folder IN LISTS OSG_FREE_FOLDERS)
  file(GLOB headers RELATIVE "${ROOT}" "${ROOT}/${folder}/*.h")
  list(APPEND osgFree ${headers})
endforeach()

set(errors "")
foreach(folder IN LISTS FOLDERS)
  file(GLOB files "${ROOT}/${folder}/*.h" "${ROOT}/${folder}/*.cpp")
  foreach(f IN LISTS files)
    file(RELATIVE_PATH rel "${ROOT}" "${f}")
    file(STRINGS "${f}" lines REGEX "^[ \t]*#[ \t]*include")
    set(n 0)
    foreach(line IN LISTS lines)
      if(line MATCHES "#[ \t]*include[ \t]*\"([^\"]+)\"")
        set(inc "${CMAKE_MATCH_1}")
        if(NOT inc MATCHES "^(core|eval|dist|glview|app|panels|bench)/")
          continue()  # a header of this folder named relatively, or a third-party one
        endif()
        set(ok FALSE)
        foreach(prefix ${folder} ${ALLOW_${folder}})
          string(LENGTH "${prefix}" len)
          string(SUBSTRING "${inc}" 0 ${len} head)
          if(head STREQUAL prefix)
            set(ok TRUE)
          endif()
        endforeach()
        if(folder STREQUAL "app/gui" AND rel STREQUAL "app/gui/workbench.cpp" AND inc MATCHES "^panels/")
          set(ok TRUE)
        endif()
        if(NOT ok)
          string(APPEND errors "${rel}: #include \"${inc}\" climbs out of ${folder} (allowed: ${folder} ${ALLOW_${folder}})\n")
        endif()
        if(rel IN_LIST osgFree AND inc MATCHES "\\.h$" AND NOT inc IN_LIST osgFree)
          string(APPEND errors "${rel}: #include \"${inc}\": a header the tracer compiles against includes only OSG-free headers (${inc} is not one)\n")
        endif()
      elseif(line MATCHES "#[ \t]*include[ \t]*<((imgui|GLFW/|GL/|osgViewer/)[^>]*)>")
        if(folder IN_LIST ENGINE OR folder STREQUAL "eval" OR folder STREQUAL "dist")
          string(APPEND errors "${rel}: #include <${CMAKE_MATCH_1}>: the engine and the evaluation code include no UI or GL header\n")
        endif()
      endif()
      if(rel IN_LIST osgFree AND line MATCHES "#[ \t]*include[ \t]*<((osg[A-Za-z]*|OpenThreads)/[^>]*)>")
        string(APPEND errors "${rel}: #include <${CMAKE_MATCH_1}>: a header the tracer compiles against includes no OSG header (OSG objects live in core/scene/scene_graph_map.h)\n")
      endif()
    endforeach()
  endforeach()
endforeach()

if(errors)
  # Printed unwrapped (FATAL_ERROR wraps long lines), one problem a line.
  message(NOTICE "${errors}")
  message(FATAL_ERROR "Layer check failed (above)")
endif()
if(STAMP)
  file(TOUCH "${STAMP}")
endif()
