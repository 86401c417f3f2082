# glassnav-contact: live view, JSON events, recording and replay of the contact-sensing modules. OpenCV is
# used here only, for --plot; the contact library itself stays std + POSIX.
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
glassnav_add_tool(glassnav-contact SOURCES main.cpp output.cpp plot.cpp
                  LINK glassnav::contact CLI11::CLI11 opencv_core opencv_imgproc opencv_imgcodecs)
