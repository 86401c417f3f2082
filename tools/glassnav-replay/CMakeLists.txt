# glassnav-replay: segmenter + GlassDetector + GlassSurfaceMap + VolumetricMap over a recorded sequence,
# configured as the navigator's parts (NavigatorConfig::withGeometry, glassnav::navigation).
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
if(TARGET glassnav_perception AND TARGET glassnav_map AND TARGET glassnav_io AND TARGET glassnav_navigation)
  glassnav_add_tool(glassnav-replay SOURCES main.cpp outputs.cpp
                    LINK glassnav::navigation glassnav::perception glassnav::map glassnav::io CLI11::CLI11
                         nlohmann_json::nlohmann_json opencv_core opencv_imgproc opencv_imgcodecs)
endif()
