set(SP_LAB_CAMERA_SOURCES virtual_lab.cpp)
