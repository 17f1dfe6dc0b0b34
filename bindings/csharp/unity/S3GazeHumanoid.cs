// SPDX-License-Identifier: MIT
// S3GazeHumanoid.cs: a MonoBehaviour sample for a Unity Humanoid avatar (head and eye bones,
// blink blendshapes) fed from an AudioSource. DOCUMENTATION ONLY: no Unity runs on the machine
// that tests s3gaze, so this file is not compiled by CI (S3Gaze.cs, which it uses, is; see
// bindings/csharp/README.md). Copy S3Gaze.cs and this file into Assets/, and the native library
// (s3gaze.dll / libs3gaze.so / libs3gaze.dylib) into Assets/Plugins/.
//
// Two agents: the character (agent 0, its voice from `voice`) and the user (agent 1, the
// microphone through `micSource`, or silence). Audio reaches OnAudioFilterRead on Unity's
// audio thread; it is copied into a lock-free ring and pushed from LateUpdate() (the session
// belongs to one thread). Frames arrive s3gaze.Session.LatencySeconds (~1.3 s) after their
// audio: delay the character's voice by that much (or push its TTS audio ahead) to stay in sync.
using System.Threading;
using UnityEngine;

public class S3GazeHumanoid : MonoBehaviour {
  public Animator animator;                 // Humanoid avatar
  public SkinnedMeshRenderer face;          // with eyeBlinkLeft / eyeBlinkRight blendshapes
  public TextAsset sceneJson;               // an s3gaze scene (two agents; see docs/scene-schema.md)
  public ulong seed = 1;

  S3Gaze.Session session;
  S3Gaze.Frame[] frames = new S3Gaze.Frame[2 * 64];
  Transform head, eyeL, eyeR;
  Quaternion headRest, eyeLRest, eyeRRest;
  int blinkL = -1, blinkR = -1;
  float[] lids = new float[2];
  int rate;
  // audio thread -> main thread ring (single producer, single consumer)
  float[] ring = new float[1 << 16];
  int written, read;

  void Start() {
    rate = AudioSettings.outputSampleRate;
    session = S3Gaze.Session.FromJson(sceneJson.text, null,
        new S3Gaze.Options { Seed = seed, Fps = 0, SampleRates = new[] { rate, rate }, Stall = S3Gaze.StallRule.Silence });
    head = animator.GetBoneTransform(HumanBodyBones.Head);
    eyeL = animator.GetBoneTransform(HumanBodyBones.LeftEye);
    eyeR = animator.GetBoneTransform(HumanBodyBones.RightEye);
    headRest = head.localRotation;
    eyeLRest = eyeL ? eyeL.localRotation : Quaternion.identity;
    eyeRRest = eyeR ? eyeR.localRotation : Quaternion.identity;
    blinkL = face.sharedMesh.GetBlendShapeIndex("eyeBlinkLeft");
    blinkR = face.sharedMesh.GetBlendShapeIndex("eyeBlinkRight");
  }

  // Unity's audio thread: the character's voice as it plays (mono mix of the channels).
  void OnAudioFilterRead(float[] data, int channels) {
    int w = written;
    for (int i = 0; i < data.Length; i += channels) {
      float s = 0;
      for (int c = 0; c < channels; ++c) s += data[i + c];
      ring[w++ & (ring.Length - 1)] = s / channels;
    }
    Volatile.Write(ref written, w);
  }

  float[] block = new float[4096];
  float[] silence = new float[4096];

  void LateUpdate() {
    int w = Volatile.Read(ref written);
    while (read < w) {
      int n = Mathf.Min(block.Length, w - read);
      for (int i = 0; i < n; ++i) block[i] = ring[(read + i) & (ring.Length - 1)];
      session.PushF32(0, block, n, rate);      // the character's voice
      session.PushF32(1, silence, n, rate);    // the user's microphone would go here (agent 1)
      read += n;
    }
    int k;
    S3Gaze.Frame last = default(S3Gaze.Frame);
    bool any = false;
    while ((k = session.Pull(frames)) > 0) { last = frames[2 * (k - 1)]; any = true; }
    if (!any) return;
    // s3gaze's angles are in the character's frame (the avatar root, facing +Z): turn them into
    // world rotations about the root, then apply them on top of the bones' rest pose (so the
    // bones' own axes and rolls do not matter). Run in LateUpdate when an Animator also moves them.
    Quaternion root = animator.transform.rotation, inv = Quaternion.Inverse(root);
    float x, y, z2;
    S3Gaze.UnityFrame.HeadEuler(last, out x, out y, out z2);
    Quaternion qh = root * Quaternion.Euler(x, y, z2) * inv;
    Quaternion headRestWorld = head.parent.rotation * headRest;
    head.rotation = qh * headRestWorld;
    S3Gaze.UnityFrame.EyeLeftEuler(last, out x, out y);
    if (eyeL) eyeL.rotation = qh * (root * Quaternion.Euler(x, y, 0) * inv) * headRestWorld * eyeLRest;
    S3Gaze.UnityFrame.EyeRightEuler(last, out x, out y);
    if (eyeR) eyeR.rotation = qh * (root * Quaternion.Euler(x, y, 0) * inv) * headRestWorld * eyeRRest;
    // The lids follow the eyes' pitch and include the blink (S3Gaze.Session.FrameLids; ARKit:
    // eyeBlink = max(0, lid)); a library older than minor ABI 2 gives the blink alone.
    if (S3Gaze.Session.AbiMinor >= 2) S3Gaze.Session.FrameLids(last, lids); else lids[0] = lids[1] = last.Blink;
    if (blinkL >= 0) face.SetBlendShapeWeight(blinkL, 100f * Mathf.Max(0f, lids[0]));
    if (blinkR >= 0) face.SetBlendShapeWeight(blinkR, 100f * Mathf.Max(0f, lids[1]));
  }

  void OnDestroy() { if (session != null) session.Dispose(); }
}
