geomocap_test(pipeline_test SOURCES parallel_test.cc sequence_spec_test.cc extraction_accuracy_test.cc label_accuracy_test.cc track_accuracy_test.cc pose2d_accuracy_test.cc track3d_accuracy_test.cc pose3d_accuracy_test.cc
  LIBS geomocap::pipeline geomocap::synth)
