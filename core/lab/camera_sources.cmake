set(SP_LAB_CAMERA_SOURCES camera_model.cpp hdr.cpp repeat_noise.cpp virtual_lab.cpp)
