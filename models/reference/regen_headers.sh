#!/bin/sh
# SPDX-License-Identifier: MIT
# Regenerates the test weight headers tests/support/weights/s3gaze/models/test_*.hpp (test-only,
# not installed) from the committed references in tests/data/net/ (made by make_references.py).
# Run from the repository root. Optional argument: output directory (default
# tests/support/weights/s3gaze/models). tests/net/test_generator.cpp
# runs this script into a temporary directory and diffs every header with the committed one.
set -e
G="/usr/bin/python3 models/tools/export_weights.py"
D=tests/data/net
O=${1:-tests/support/weights/s3gaze/models}
$G --state-dict $D/lstm_h64.json --arch "lstm:lstm(65,64) | dense:dense(64,1,sigmoid)" --name test_lstm_h64 --recipe "models/reference/make_references.py (shared torch reference)" --out $O/test_lstm_h64.hpp
$G --state-dict $D/lstm_h64.json --arch "lstm:lstm(65,64) | dense:dense(64,1,sigmoid)" --name test_lstm_h64_bf16 --storage bf16 --out $O/test_lstm_h64_bf16.hpp
$G --state-dict $D/lstm_h64.json --arch "lstm:lstm(65,64) | dense:dense(64,1,sigmoid)" --name test_lstm_h64_fp16 --storage fp16 --out $O/test_lstm_h64_fp16.hpp
$G --state-dict $D/gru.json --arch "gru:gru(16,24)" --name test_gru --out $O/test_gru.hpp
$G --state-dict $D/stack2.json --arch "rnn:lstm(12,20) | rnn:lstm(20,20,l=1) | head:dense(20,2,tanh)" --name test_stack2 --out $O/test_stack2.hpp
$G --state-dict $D/bilstm.json --arch "rnn:bilstm(10,12,lookahead=4)" --name test_bilstm --out $O/test_bilstm.hpp
$G --state-dict $D/bigru.json --arch "rnn:bigru(10,12,lookahead=3)" --name test_bigru --out $O/test_bigru.hpp
$G --state-dict $D/attention.json --arch "attn:attention(16,10,heads=4,lookahead=2)" --name test_attention --out $O/test_attention.hpp
$G --state-dict $D/rhythm.json --arch "rnn:bilstm(8,8,lookahead=3) | attn:attention(16,12,heads=2,lookahead=3) | head:dense(16,3)" --name test_rhythm --out $O/test_rhythm.hpp
for a in identity relu sigmoid tanh; do
  $G --state-dict $D/dense_acts.json --arch "dense:dense(65,37,$a)" --name test_dense_$a --out $O/test_dense_$a.hpp
done
