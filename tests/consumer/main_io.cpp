// SPDX-License-Identifier: MIT
#include <nlohmann/json.hpp>
#include <s3gaze/s3gaze.hpp>
int main() { return nlohmann::json::parse("{\"a\":1}")["a"].get<int>() == 1 ? 0 : 1; }
