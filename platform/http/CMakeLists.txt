# myoface_platform_http: the live page of `myoface run --http` (libwebsockets for HTTP and
# the WebSocket, libjpeg-turbo for the frames). The page's script is bundled at build time
# by esbuild from web/src with three.js, both from the npm registry (web/package-lock.json),
# and compiled into the library with its HTML. MYOFACE_WITH_HTTP=OFF builds a server whose
# Start() says the build has no page (live_page_server_absent.cpp).
find_package(Threads REQUIRED)
if(MYOFACE_WITH_HTTP)
  find_package(PkgConfig REQUIRED)
  pkg_check_modules(LWS REQUIRED IMPORTED_TARGET libwebsockets)
  find_package(JPEG REQUIRED)
  find_program(MYOFACE_NPM npm)
  if(NOT MYOFACE_NPM)
    message(FATAL_ERROR "the live page needs npm at build time (apt-get install npm), "
                        "or configure with -DMYOFACE_WITH_HTTP=OFF")
  endif()
  set(web_src ${CMAKE_CURRENT_SOURCE_DIR}/web)
  set(web_out ${CMAKE_CURRENT_BINARY_DIR}/web)
  # npm ci in the build tree (the source tree stays clean); esbuild then finds three.js
  # there through NODE_PATH.
  add_custom_command(
    OUTPUT ${web_out}/node_modules/.package-lock.json
    COMMAND ${CMAKE_COMMAND} -E make_directory ${web_out}
    COMMAND ${CMAKE_COMMAND} -E copy ${web_src}/package.json ${web_src}/package-lock.json ${web_out}/
    COMMAND ${MYOFACE_NPM} ci --prefix ${web_out} --no-audit --no-fund --loglevel=error
    DEPENDS ${web_src}/package.json ${web_src}/package-lock.json
    COMMENT "npm ci for the live page (three.js, esbuild)"
    VERBATIM)
  add_custom_command(
    OUTPUT ${web_out}/app.js
    COMMAND ${CMAKE_COMMAND} -E env NODE_PATH=${web_out}/node_modules
            ${web_out}/node_modules/.bin/esbuild ${web_src}/src/app.js --bundle --minify
            --format=iife --target=es2019 --log-level=warning --outfile=${web_out}/app.js
    DEPENDS ${web_out}/node_modules/.package-lock.json ${web_src}/src/app.js
    COMMENT "esbuild: the live page's app.js"
    VERBATIM)
  set(MYOFACE_HTTP_INDEX ${web_src}/index.html)
  set(MYOFACE_HTTP_APP_JS ${web_out}/app.js)
  configure_file(src/web_assets.cpp.in ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp @ONLY)
  set_source_files_properties(${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp PROPERTIES
    OBJECT_DEPENDS "${web_out}/app.js;${web_src}/index.html")
  add_library(myoface_platform_http
    src/live_page_server.cpp
    src/live_page_sink.cpp
    src/jpeg_gray_encoder.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp)
  target_link_libraries(myoface_platform_http PRIVATE PkgConfig::LWS JPEG::JPEG)
else()
  add_library(myoface_platform_http src/live_page_server_absent.cpp src/live_page_sink.cpp)
endif()
add_library(myoface::platform_http ALIAS myoface_platform_http)
target_include_directories(myoface_platform_http
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/platform/include>
         $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(myoface_platform_http
  PUBLIC myoface_runtime
  PRIVATE Threads::Threads myoface_warnings)
# Not exported: the page is part of the `myoface` program for now (its private
# libwebsockets/libjpeg link would otherwise have to be found by every consumer of the
# CMake package).
