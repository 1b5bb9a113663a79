# Scoring the stages against the synthetic sequences' ground truth (the `eval` and `batch eval`
# tables): segmentation, extraction, labelling, tracking, retargeting. Above pipeline, whose
# runners it scores; nothing that captures links it.
geomocap_module(evaluation
  SOURCES segmentation_eval.cc extraction_eval.cc intra_eval.cc track_eval.cc track3d_eval.cc retarget_eval.cc batch_tables.cc
  PUBLIC_DEPS geomocap::core geomocap::eval geomocap::features geomocap::retarget geomocap::rig geomocap::pipeline opencv_core
  PRIVATE_DEPS geomocap::media geomocap::segment opencv_imgproc opencv_imgcodecs)
