// SPDX-License-Identifier: MIT
// S3GazeTest SCENE REFERENCE.bin NOSCAN_REFERENCE.bin: the C# binding under mono.
//  1. Streams the scene's two WAVs through S3Gaze.Session (alice as int16 in 10 ms blocks, bob as
//     float in 37 ms blocks), pulling as it goes: the frames are byte-identical to REFERENCE.bin
//     (the C++ pipeline's frames for seed 7 at 30 fps, which the C test shows equal the C API's),
//     and to the binding's offline Animate().
//  2. Errors arrive as S3GazeException with the library's code and message.
//  3. UnityFrame: the conversion to Unity's left-handed Y-up frame, checked against rotation
//     matrices built from the conventions (docs/conventions.md) and Unity's Euler order.
//  4. A scene that changes while live: keys given through SetAgentPose / SetHotspot while
//     streaming give the frames of the same keys at init, byte for byte; errors throw.
//  5. Options.FaceScan = false: streamed and offline frames byte-identical to NOSCAN_REFERENCE.bin
//     (the C++ pipeline without face scanning, capi_reference --no-face-scan; the C test shows the
//     C API's JSON of it equals the tool's --no-face-scan output); in focus on the partner the
//     look-at point is the partner's eye midpoint, while with it on most such frames are off it.
using System;
using System.IO;
using System.Runtime.InteropServices;
using S3Gaze;

static class S3GazeTest {
  static int failures = 0;
  static void Check(bool ok, string what) {
    if (!ok) {
      Console.Error.WriteLine("FAILED: " + what);
      ++failures;
    }
  }

  static byte[] Bytes(Frame[] f, int count) {
    int size = Marshal.SizeOf(typeof(Frame));
    var b = new byte[size * count];
    var h = GCHandle.Alloc(f, GCHandleType.Pinned);
    try { Marshal.Copy(h.AddrOfPinnedObject(), b, 0, b.Length); } finally { h.Free(); }
    return b;
  }

  static bool Same(byte[] a, byte[] b) {
    if (a.Length != b.Length) return false;
    for (int i = 0; i < a.Length; ++i) if (a[i] != b[i]) return false;
    return true;
  }

  // Streams the demo's WAVs through s: alice as int16 in 10 ms blocks, bob as float in 37 ms
  // blocks, pulling as it goes. Returns the frames (got of them, AgentCount entries each).
  static Frame[] StreamDemo(Session s, string scene, int capacity, out int got) {
    string dir = Path.GetDirectoryName(scene);
    int ra, rb;
    float[] a = Session.ReadWav(Path.Combine(dir, "alice.wav"), out ra);
    float[] b = Session.ReadWav(Path.Combine(dir, "bob.wav"), out rb);
    var a16 = new short[a.Length];
    for (int i = 0; i < a.Length; ++i) a16[i] = (short)Math.Round(a[i] * 32768.0);
    var all = new Frame[capacity];
    var buf = new Frame[2 * 64];
    int pa = 0, pb = 0;
    got = 0;
    while (pa < a.Length || pb < b.Length) {
      if (pa < a.Length) {
        int m = Math.Min(160, a.Length - pa);
        var blk = new short[m];
        Array.Copy(a16, pa, blk, 0, m);
        if (s.PushI16(0, blk, ra)) pa += m;
      }
      if (pb < b.Length) {
        int m = Math.Min(592, b.Length - pb);
        var blk = new float[m];
        Array.Copy(b, pb, blk, 0, m);
        if (s.PushF32(1, blk, rb)) pb += m;
      }
      int k;
      while ((k = s.Pull(buf)) > 0) { Array.Copy(buf, 0, all, got * 2, k * 2); got += k; }
    }
    while (!s.Finish()) { int k = s.Pull(buf); Array.Copy(buf, 0, all, got * 2, k * 2); got += k; }
    { int k; while ((k = s.Pull(buf)) > 0) { Array.Copy(buf, 0, all, got * 2, k * 2); got += k; } }
    return all;
  }

  static void Streaming(string scene, string reference) {
    byte[] refBytes = File.ReadAllBytes(reference);
    Check(Marshal.SizeOf(typeof(Frame)) == 60, "Frame is 60 bytes");
    Check(refBytes.Length > 60 * 1000, "the reference loaded");
    using (var s = Session.Open(scene, new Options { Seed = 7, Fps = 30 })) {
      Check(s.AgentCount == 2 && s.AgentName(0) == "alice", "agents");
      int got;
      var all = StreamDemo(s, scene, refBytes.Length / 60 + 64, out got);
      Console.WriteLine("streamed " + got + " frames; reference " + refBytes.Length / 120);
      Check(Same(Bytes(all, got * 2), refBytes), "streamed frames byte-identical to the C API / C++ pipeline");
      Frame[] off = s.Animate();
      Check(Same(Bytes(off, off.Length), refBytes), "offline Animate() byte-identical");
      int averted = 0;
      foreach (var f in off) averted += f.State;
      Check(averted > 0 && averted < off.Length, "both gaze states occur");
      // Lids (minor ABI 2): the law of each eye's pitch and the blink, c = g + (1 - g) blink
      // with g = pitch / 50 deg down (1:1), 0.8 pitch / 50 deg up, within [-0.56, 1].
      var lids = new float[2];
      int lowered = 0, raised = 0;
      double worstLid = 0;
      foreach (var f in off) {
        Session.FrameLids(f, lids);
        for (int e = 0; e < 2; ++e) {
          double p = (e == 0 ? f.EyeLeftPitch : f.EyeRightPitch) * 180.0 / Math.PI;
          double g = p >= 0 ? Math.Min(1.0, p / 50.0) : Math.Max(-0.56, 0.8 * p / 50.0);
          double want = g + (1 - g) * f.Blink;
          worstLid = Math.Max(worstLid, Math.Abs(lids[e] - want));
          if (f.Blink == 0 && lids[e] > 0.1) ++lowered;
          if (f.Blink == 0 && lids[e] < -0.1) ++raised;
        }
      }
      Console.WriteLine("lids: worst |lid - law| " + worstLid.ToString("E2") + ", lowered " + lowered + ", raised " + raised);
      Check(worstLid < 1e-4 && lowered > 0 && raised > 0, "FrameLids follows the eyes' pitch and the blink");
    }
  }

  static void Errors(string scene) {
    try {
      Session.Open(scene + ".missing.json");
      Check(false, "a missing scene throws");
    } catch (S3GazeException e) {
      Check(e.Code == Status.IoError && e.Message.Contains(".missing.json"), "missing scene: " + e.Message);
    }
    try {
      Session.FromJson("{\"agents\": [{\"name\": \"a\", \"position\": [0, 1], \"facing\": [0, 0, 1]}]}");
      Check(false, "a bad scene throws");
    } catch (S3GazeException e) {
      Check(e.Code == Status.BadInput && e.Message.Contains("/agents/0/position"), "bad scene: " + e.Message);
    }
    using (var s = Session.Open(scene)) {
      try {
        s.PushF32(5, new float[160], 16000);
        Check(false, "bad agent throws");
      } catch (S3GazeException e) {
        Check(e.Code == Status.InvalidArgument && e.Message.Contains("agent 5"), "bad agent: " + e.Message);
      }
    }
  }

  // ---- Unity conversion ------------------------------------------------------------------
  // Component rotation matrices (the same formulas in both frames; handedness only changes
  // what a positive angle looks like).
  static double[,] Rx(double a) { double c = Math.Cos(a), s = Math.Sin(a); return new double[,] { { 1, 0, 0 }, { 0, c, -s }, { 0, s, c } }; }
  static double[,] Ry(double a) { double c = Math.Cos(a), s = Math.Sin(a); return new double[,] { { c, 0, s }, { 0, 1, 0 }, { -s, 0, c } }; }
  static double[,] Rz(double a) { double c = Math.Cos(a), s = Math.Sin(a); return new double[,] { { c, -s, 0 }, { s, c, 0 }, { 0, 0, 1 } }; }
  static double[,] Mul(double[,] a, double[,] b) {
    var r = new double[3, 3];
    for (int i = 0; i < 3; ++i) for (int j = 0; j < 3; ++j) for (int k = 0; k < 3; ++k) r[i, j] += a[i, k] * b[k, j];
    return r;
  }
  static double[] Apply(double[,] m, double x, double y, double z) {
    return new[] { m[0, 0] * x + m[0, 1] * y + m[0, 2] * z, m[1, 0] * x + m[1, 1] * y + m[1, 2] * z, m[2, 0] * x + m[2, 1] * y + m[2, 2] * z };
  }
  // Unity's Quaternion.Euler(x, y, z) in degrees: z about Z, then x about X, then y about Y.
  static double[,] UnityEuler(double xd, double yd, double zd) {
    const double r = Math.PI / 180;
    return Mul(Ry(yd * r), Mul(Rx(xd * r), Rz(zd * r)));
  }
  static double[,] FromQuat(double x, double y, double z, double w) {
    return new double[,] {
      { 1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w) },
      { 2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w) },
      { 2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y) } };
  }
  static double MaxDiff(double[,] a, double[,] b) {
    double d = 0;
    for (int i = 0; i < 3; ++i) for (int j = 0; j < 3; ++j) d = Math.Max(d, Math.Abs(a[i, j] - b[i, j]));
    return d;
  }

  static void Unity() {
    var M = new double[,] { { -1, 0, 0 }, { 0, 1, 0 }, { 0, 0, 1 } };
    var rng = new Random(5);
    double worst = 0, worstQ = 0;
    for (int t = 0; t < 1000; ++t) {
      var f = new Frame { HeadPitch = (float)(rng.NextDouble() - 0.5), HeadYaw = (float)(2 * rng.NextDouble() - 1),
                          HeadRoll = (float)(rng.NextDouble() - 0.5) };
      // s3gaze's head rotation (docs/conventions.md), mirrored into Unity's frame: M R M
      var R = Mul(Ry(f.HeadYaw), Mul(Rx(f.HeadPitch), Rz(f.HeadRoll)));
      var expected = Mul(M, Mul(R, M));
      float ex, ey, ez;
      UnityFrame.HeadEuler(f, out ex, out ey, out ez);
      worst = Math.Max(worst, MaxDiff(UnityEuler(ex, ey, ez), expected));
      double qx, qy, qz, qw;
      UnityFrame.HeadQuaternion(f, out qx, out qy, out qz, out qw);
      worstQ = Math.Max(worstQ, MaxDiff(FromQuat(qx, qy, qz, qw), R));  // the quaternion is s3gaze's R
      float ux, uy, uz, uw;
      UnityFrame.Rotation(qx, qy, qz, qw, out ux, out uy, out uz, out uw);
      worstQ = Math.Max(worstQ, MaxDiff(FromQuat(ux, uy, uz, uw), expected));
    }
    Console.WriteLine("unity: max |Euler - M R M| = " + worst.ToString("E2") + ", quaternion " + worstQ.ToString("E2"));
    Check(worst < 1e-5 && worstQ < 1e-5, "UnityFrame rotations equal the mirrored s3gaze rotations");
    // Meaning: a head yawed +30 deg (to the character's left) faces Unity's -X (the character's
    // left in Unity, whose right is +X); pitch +20 deg (down) lowers the forward vector.
    {
      var f = new Frame { HeadYaw = (float)(30 * Math.PI / 180) };
      float ex, ey, ez;
      UnityFrame.HeadEuler(f, out ex, out ey, out ez);
      var fw = Apply(UnityEuler(ex, ey, ez), 0, 0, 1);
      Check(fw[0] < -0.49 && fw[0] > -0.51 && Math.Abs(fw[1]) < 1e-9, "yaw left -> Unity -X");
      f = new Frame { HeadPitch = (float)(20 * Math.PI / 180) };
      UnityFrame.HeadEuler(f, out ex, out ey, out ez);
      fw = Apply(UnityEuler(ex, ey, ez), 0, 0, 1);
      Check(fw[1] < -0.34 && Math.Abs(fw[0]) < 1e-9, "pitch down -> Unity forward goes down");
      float px, py, pz;
      UnityFrame.Point(1, 1.6f, 2, out px, out py, out pz);  // 1 m to the left of a character at the origin facing +Z
      Check(px == -1 && py == 1.6f && pz == 2, "points mirror X");
      // The eye ray toward a look-at point: eye yaw to the left, Unity's eye forward points at the mirrored point.
      double yaw = Math.Atan2(1, 2);
      var e = new Frame { EyeLeftYaw = (float)yaw };
      float eyx, eyy;
      UnityFrame.EyeLeftEuler(e, out eyx, out eyy);
      var d = Apply(UnityEuler(eyx, eyy, 0), 0, 0, 1);
      double n = Math.Sqrt(px * px + pz * pz);
      Check(Math.Abs(d[0] - px / n) < 1e-6 && Math.Abs(d[2] - pz / n) < 1e-6, "eye ray hits the mirrored look-at point");
    }
  }

  // ---- A scene that changes while live -----------------------------------------------------
  // ann moves (7 keys) and the hotspot cam moves with a salience jump (a capture): a session
  // holding only the first keys, given the others through SetAgentPose / SetHotspot while
  // streaming (each before the stream decides past the previous key), streams the frames of a
  // session that held every key from the start, byte for byte (the C test's case 7, in C#).
  const int LiveKeys = 7;
  static double AnnT(int i) { return i == 0 ? 0.0 : 0.85 * i + 0.013; }
  static float[] AnnPos(int i) { return new[] { -0.5f + 0.04f * (i % 3), 1.6f, 0.1f * (i % 2) }; }
  static float[] AnnFacing(int i) { return (i % 3) == 2 ? new[] { 0f, 0f, 1f } : new[] { 1f, 0f, 0f }; }
  static double CamT(int i) { return 0.7 * i; }
  static float[] CamPos(int i) { return new[] { -1.0f + 0.3f * i, 1.5f, 1.5f }; }
  static float CamSalience(int i) { return i == 4 ? 0.9f : 0.3f; }
  static string G(double v) { return v.ToString("R", System.Globalization.CultureInfo.InvariantCulture); }
  static string V(float[] v) { return "[" + G(v[0]) + ", " + G(v[1]) + ", " + G(v[2]) + "]"; }
  static string LiveJson(int count) {
    var sb = new System.Text.StringBuilder("{\"fps\": 30, \"agents\": [{\"name\": \"ann\", \"partner\": \"ben\", \"keys\": [");
    for (int i = 0; i < count; ++i)
      sb.Append((i > 0 ? ", " : "") + "{\"t\": " + G(AnnT(i)) + ", \"position\": " + V(AnnPos(i)) + ", \"facing\": " + V(AnnFacing(i)) + "}");
    sb.Append("]}, {\"name\": \"ben\", \"position\": [0.5, 1.65, 0.0], \"facing\": [-1, 0, 0]}], \"hotspots\": [{\"name\": \"cam\", \"keys\": [");
    for (int i = 0; i < count; ++i)
      sb.Append((i > 0 ? ", " : "") + "{\"t\": " + G(CamT(i)) + ", \"position\": " + V(CamPos(i)) + ", \"salience\": " + G(CamSalience(i)) + "}");
    sb.Append("]}]}");
    return sb.ToString();
  }

  // Streams `s` in 10 ms blocks of the two tracks; `live` (or null) is called before each block
  // with the time the pushed audio reaches after it.
  static Frame[] Stream(Session s, float[][] tr, Action<double> live) {
    var all = new Frame[2 * (tr[0].Length / 160 + 64)];
    var buf = new Frame[2 * 64];
    var blk = new float[160];
    int got = 0;
    s.Reset();
    Action drain = () => { int k; while ((k = s.Pull(buf)) > 0) { Array.Copy(buf, 0, all, got * 2, k * 2); got += k; } };
    for (int off = 0; off < tr[0].Length; off += 160) {
      if (live != null) live((off + 160) / 16000.0);
      for (int a = 0; a < 2; ++a) {
        Array.Copy(tr[a], off, blk, 0, 160);
        Check(s.PushF32(a, blk, 160, 16000), "push accepted");
      }
      drain();
    }
    while (!s.Finish()) drain();
    drain();
    Array.Resize(ref all, got * 2);
    return all;
  }

  static void Live() {
    Check(Session.AbiMinor >= 1, "the library has minor ABI >= 1");
    const int samples = 16000 * 7;
    var tr = new float[2][];
    for (int a = 0; a < 2; ++a) {
      tr[a] = new float[samples];
      for (int i = 0; i < samples; ++i) {
        double t = i / 16000.0;
        bool on = ((int)(t / 1.7) % 2) == a;
        tr[a][i] = on ? (float)(0.3 * Math.Sin(2 * Math.PI * (a == 1 ? 120 : 190) * t) * (0.6 + 0.4 * Math.Sin(2 * Math.PI * 4 * t))) : 0f;
      }
    }
    var o = new Options { Seed = 13 };
    Frame[] full, still, live;
    using (var s = Session.FromJson(LiveJson(LiveKeys), null, o)) full = Stream(s, tr, null);
    using (var s = Session.FromJson(LiveJson(1), null, o)) {
      still = Stream(s, tr, null);
      double lat = Session.LatencySeconds;
      int nextAnn = 1, nextCam = 1;
      live = Stream(s, tr, reach => {
        while (nextAnn < LiveKeys && reach > AnnT(nextAnn - 1) + lat - 0.02) {
          Check(s.NextSceneTime <= AnnT(nextAnn - 1), "ann's key is not decided past yet");
          s.SetAgentPose(0, AnnT(nextAnn), AnnPos(nextAnn), AnnFacing(nextAnn));
          ++nextAnn;
        }
        while (nextCam < LiveKeys && reach > CamT(nextCam - 1) + lat - 0.02) {
          Check(s.NextSceneTime <= CamT(nextCam - 1), "cam's key is not decided past yet");
          s.SetHotspot(0, CamT(nextCam), CamPos(nextCam), CamSalience(nextCam));
          ++nextCam;
        }
      });
      Check(nextAnn == LiveKeys && nextCam == LiveKeys, "every key was given while streaming");
      // errors while a stream runs: codes and messages, nothing changed
      s.Reset();
      s.PushF32(0, new float[160], 16000);
      double t0 = s.NextSceneTime + 10.0;
      var pos = new[] { 0f, 1.6f, 0f };
      var fac = new[] { 0f, 0f, 1f };
      Action<Action, Status, string> expect = (call, code, text) => {
        try {
          call();
          Check(false, "throws " + code + ": " + text);
        } catch (S3GazeException e) {
          Check(e.Code == code && e.Message.Contains(text), "live error " + code + ": " + e.Message);
        }
      };
      expect(() => s.SetAgentPose(2, t0, pos, fac), Status.InvalidArgument, "unknown agent 2");
      expect(() => s.SetHotspot(1, t0, pos, 0.5f), Status.InvalidArgument, "unknown hotspot 1");
      expect(() => s.SetAgentPose(0, t0, pos, new[] { 0f, 0f, 0f }), Status.InvalidArgument, "");
      expect(() => s.SetHotspot(0, t0, pos, 1.5f), Status.OutOfRange, "salience 1.5 above 1");
      expect(() => s.SetHotspot(0, double.NaN, pos, 0.5f), Status.NonFinite, "");
      try {
        s.SetAgentPose(0, t0, new[] { 0f, 1f }, fac);
        Check(false, "a 2-float position throws");
      } catch (ArgumentException) {
      }
    }
    Console.WriteLine("live: " + live.Length / 2 + " frames streamed with keys given live; reference " + full.Length / 2);
    Check(full.Length > 2 * 200 && live.Length == full.Length && still.Length == full.Length, "frame counts");
    Check(!Same(Bytes(full, full.Length), Bytes(still, still.Length)), "the motion changes the frames");
    Check(Same(Bytes(live, live.Length), Bytes(full, full.Length)), "keys given live = the same keys at init, byte for byte");
  }

  // Focus frames of agent a on its partner: the largest distance of the look-at point from the
  // partner's eye midpoint (the demo's agents stand still), and how many are more than 2 mm off.
  static double FocusOffsets(Frame[] f, int a, out int focus, out int away) {
    float[][] eyes = { new[] { -0.6f, 1.6f, 0.0f }, new[] { 0.6f, 1.7f, 0.0f } };
    int p = 1 - a;
    double worst = 0;
    focus = away = 0;
    for (int k = a; k < f.Length; k += 2) {
      if (f[k].State != 0 || f[k].Target != p) continue;
      double dx = f[k].LookAtX - eyes[p][0], dy = f[k].LookAtY - eyes[p][1], dz = f[k].LookAtZ - eyes[p][2];
      double d = Math.Sqrt(dx * dx + dy * dy + dz * dz);
      ++focus;
      if (d > 2e-3) ++away;
      worst = Math.Max(worst, d);
    }
    return worst;
  }

  static void FaceScan(string scene, string reference, string noscanReference) {
    byte[] refBytes = File.ReadAllBytes(reference), noscan = File.ReadAllBytes(noscanReference);
    Check(noscan.Length == refBytes.Length && !Same(noscan, refBytes), "the references with and without face scanning differ");
    Check(Session.AbiMinor >= 3, "minor ABI 3 (s3gaze_options.face_scan)");
    using (var s = Session.Open(scene, new Options { Seed = 7, Fps = 30, FaceScan = false })) {
      int got;
      var all = StreamDemo(s, scene, noscan.Length / 60 + 64, out got);
      Check(Same(Bytes(all, got * 2), noscan), "FaceScan = false: streamed frames byte-identical to the C++ pipeline without face scanning");
      Frame[] off = s.Animate();
      Check(Same(Bytes(off, off.Length), noscan), "FaceScan = false: offline Animate() byte-identical");
      Frame[] on;
      using (var d = Session.Open(scene, new Options { Seed = 7, Fps = 30 })) on = d.Animate();
      Check(Same(Bytes(on, on.Length), refBytes), "FaceScan left at its default: the reference (face scanning)");
      // The look-at point at 100 fps (one frame per decision tick; at other rates a frame can
      // blend two ticks' points).
      using (var d = Session.Open(scene, new Options { Seed = 7, Fps = 100, FaceScan = false })) off = d.Animate();
      using (var d = Session.Open(scene, new Options { Seed = 7, Fps = 100, FaceScan = true })) on = d.Animate();
      for (int a = 0; a < 2; ++a) {
        int focus, away;
        double worst = FocusOffsets(off, a, out focus, out away);
        Console.WriteLine("100 fps, face scan off: agent " + a + ": " + focus + " focus frames, largest offset from the partner's eye midpoint " + worst.ToString("E2") + " m");
        Check(focus > 100 && worst < 1e-4, "FaceScan = false: focus holds the partner's eye midpoint");
        FocusOffsets(on, a, out focus, out away);
        Console.WriteLine("100 fps, face scan on: agent " + a + ": " + away + " of " + focus + " focus frames more than 2 mm off it");
        Check(focus > 100 && away > focus / 2, "FaceScan on: the fixations move about the face");
      }
    }
  }

  static int Main(string[] args) {
    if (args.Length != 3) {
      Console.Error.WriteLine("usage: S3GazeTest SCENE REFERENCE.bin NOSCAN_REFERENCE.bin");
      return 2;
    }
    Console.WriteLine("s3gaze " + Session.Version + ", latency " + Session.LatencySeconds + " s");
    Streaming(args[0], args[1]);
    Errors(args[0]);
    Unity();
    Live();
    FaceScan(args[0], args[1], args[2]);
    if (failures > 0) {
      Console.Error.WriteLine(failures + " check(s) failed");
      return 1;
    }
    Console.WriteLine("all C# checks passed");
    return 0;
  }
}
