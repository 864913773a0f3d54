set(SP_LAB_CAMERA_SOURCES camera_model.cpp hdr.cpp virtual_lab.cpp)
