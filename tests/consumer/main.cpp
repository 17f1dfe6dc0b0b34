// SPDX-License-Identifier: MIT
#include <s3gaze/s3gaze.hpp>
#include <cstdio>
int main() {
  s3gaze::rng r(42);
  s3gaze::static_vector<double, 4> v;
  v.push_back(r.uniform());
  std::printf("s3gaze %s %d\n", S3GAZE_VERSION_STRING, static_cast<int>(v.size()));
  return v.size() == 1 ? 0 : 1;
}
