#include "geomocap/core/status.h"

#include <gtest/gtest.h>

namespace geomocap {
namespace {

StatusOr<int> Half(int v) {
  if (v % 2 != 0) return InvalidArgumentError("odd value " + std::to_string(v));
  return v / 2;
}

Status Quarter(int v, int* out) {
  GEOMOCAP_ASSIGN_OR_RETURN(const int half, Half(v));
  GEOMOCAP_ASSIGN_OR_RETURN(*out, Half(half));
  return Status::Ok();
}

TEST(Status, OkAndErrors) {
  EXPECT_TRUE(Status::Ok().ok());
  const Status s = DataError("bad field 'x'");
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.code(), StatusCode::kDataError);
  EXPECT_EQ(s.ToString(), "data error: bad field 'x'");
  EXPECT_EQ(s.WithContext("frame 3: ").message(), "frame 3: bad field 'x'");
  EXPECT_TRUE(Status::Ok().WithContext("ignored").ok());
}

TEST(StatusOr, PropagatesThroughMacros) {
  int q = 0;
  EXPECT_TRUE(Quarter(12, &q).ok());
  EXPECT_EQ(q, 3);
  const Status s = Quarter(6, &q);
  EXPECT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "odd value 3");
}

TEST(StatusOr, OkStatusWithoutValueIsAnInternalError) {
  const StatusOr<int> v = Status::Ok();
  EXPECT_FALSE(v.ok());
  EXPECT_EQ(v.status().code(), StatusCode::kInternal);
}

}  // namespace
}  // namespace geomocap
