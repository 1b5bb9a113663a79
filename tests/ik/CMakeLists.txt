geomocap_test(ik_test SOURCES two_link_test.cc planar_body_test.cc solver_test.cc body_fit_test.cc travel_heading_test.cc foot_contact_test.cc LIBS geomocap::ik)
