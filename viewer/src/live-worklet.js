// SPDX-License-Identifier: MIT
// AudioWorklet of the live page: input 0 = microphone, input 1 = the character's audio element.
// Collects 10 ms (rate / 100 samples) of both, then posts them with the stream position of the
// block's first sample and the context time it completed. Posting copies (a fresh pair of
// arrays per block, transferred): the page then copies them into wasm memory.
class S3GazeTap extends AudioWorkletProcessor {
  constructor() {
    super();
    this.n = Math.round(sampleRate / 100);
    this.mic = new Float32Array(this.n);
    this.tts = new Float32Array(this.n);
    this.fill = 0;
    this.pos = 0; // samples of the stream posted so far
  }
  process(inputs, outputs) {
    const m = inputs[0] && inputs[0][0], t = inputs[1] && inputs[1][0];
    const len = (m && m.length) || (t && t.length) || 128;
    for (let i = 0; i < len; ++i) {
      this.mic[this.fill] = m ? m[i] : 0;
      this.tts[this.fill] = t ? t[i] : 0;
      if (++this.fill === this.n) {
        this.port.postMessage({ pos: this.pos, frame: currentFrame + i + 1 - this.n, time: currentTime, mic: this.mic, tts: this.tts },
          [this.mic.buffer, this.tts.buffer]);
        this.mic = new Float32Array(this.n);
        this.tts = new Float32Array(this.n);
        this.pos += this.n;
        this.fill = 0;
      }
    }
    // Pass the character's audio through so it is heard.
    if (outputs[0] && outputs[0][0] && t) outputs[0][0].set(t);
    return true;
  }
}
registerProcessor("s3gaze-tap", S3GazeTap);
