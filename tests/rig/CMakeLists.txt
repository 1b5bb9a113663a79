# rig: skeleton/pose/clip, forward kinematics, sampling, the BVH reader. The real-clip tests
# read ../shared/data and ../shared/verification-samples and skip with a message without them.
geomocap_test(rig_test
  SOURCES rig_test_util.cc alloc_counter.cc skeleton_test.cc kinematics_test.cc bvh_reader_test.cc
          bvh_real_files_test.cc rig_json_test.cc smoothing_test.cc
  LIBS geomocap::rig)
