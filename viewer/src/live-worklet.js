// SPDX-License-Identifier: MIT
// AudioWorklet of the live page: input 0 = microphone, input 1 = the character's audio element.
// Collects 10 ms (rate / 100 samples) of both and posts them, with the context frame just past
// the block's last sample, straight to the page's processing worker (viewer/src/live-worker.js)
// through a MessagePort the page hands over ({ port }); the main thread is not on that path.
// Posting transfers a fresh pair of arrays per block (no SharedArrayBuffer: no cross-origin
// isolation needed). The worker acknowledges every block ({ end }) when its frames are ready;
// the lag of that acknowledgement, in context frames (the audio thread's own clock), goes back
// with the next block posted ({ acks: [end, lag, ...] }), for the page's "late" rule.
class S3GazeTap extends AudioWorkletProcessor {
  constructor() {
    super();
    this.n = Math.round(sampleRate / 100);
    this.mic = new Float32Array(this.n);
    this.tts = new Float32Array(this.n);
    this.fill = 0;
    this.out = null;
    this.acks = []; // [end, lag] pairs acknowledged since the last post
    this.port.onmessage = (e) => {
      if (!e.data.port) return;
      this.out = e.data.port;
      // Handled between render quanta: currentFrame is the first frame not yet rendered.
      this.out.onmessage = (m) => { this.acks.push(m.data.end, currentFrame - m.data.end); };
    };
  }
  process(inputs, outputs) {
    const m = inputs[0] && inputs[0][0], t = inputs[1] && inputs[1][0];
    const len = (m && m.length) || (t && t.length) || 128;
    if (this.out) {
      for (let i = 0; i < len; ++i) {
        this.mic[this.fill] = m ? m[i] : 0;
        this.tts[this.fill] = t ? t[i] : 0;
        if (++this.fill === this.n) {
          this.out.postMessage({ end: currentFrame + i + 1, mic: this.mic, tts: this.tts, acks: this.acks },
            [this.mic.buffer, this.tts.buffer]);
          this.acks = [];
          this.mic = new Float32Array(this.n);
          this.tts = new Float32Array(this.n);
          this.fill = 0;
        }
      }
    }
    // Pass the character's audio through so it is heard.
    if (outputs[0] && outputs[0][0] && t) outputs[0][0].set(t);
    return true;
  }
}
registerProcessor("s3gaze-tap", S3GazeTap);
