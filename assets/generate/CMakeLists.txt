# relief-gen-assets: writes the shipped height, normal and colour maps (assets/textures). Its output is
# committed; run it again only to change them: build/assets/generate/relief-gen-assets assets/textures
add_executable(relief-gen-assets gen_assets.cpp)
target_link_libraries(relief-gen-assets PRIVATE relief_io)
