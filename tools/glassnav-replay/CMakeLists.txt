# glassnav-replay: segmenter + GlassDetector + GlassSurfaceMap + VolumetricMap over a recorded sequence.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
if(TARGET glassnav_perception AND TARGET glassnav_map AND TARGET glassnav_io)
  glassnav_add_tool(glassnav-replay SOURCES main.cpp outputs.cpp
                    LINK glassnav::perception glassnav::map glassnav::io CLI11::CLI11 nlohmann_json::nlohmann_json
                         opencv_core opencv_imgproc opencv_imgcodecs)
endif()
