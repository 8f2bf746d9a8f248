# The project's generated assets: animz_assets holds the generators (the tests link it to check the committed
# files), animz_make_assets writes them.
add_library(animz_assets STATIC procedural.cpp)
target_include_directories(animz_assets PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(animz_assets PRIVATE animz_warnings)

add_executable(animz_make_assets make_assets.cpp)
target_link_libraries(animz_make_assets PRIVATE animz_assets animz_warnings)
target_compile_definitions(animz_make_assets PRIVATE ANIMZ_ASSETS_DIR="${CMAKE_CURRENT_SOURCE_DIR}")
