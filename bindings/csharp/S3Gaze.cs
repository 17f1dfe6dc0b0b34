// SPDX-License-Identifier: MIT
// S3Gaze.cs: C# binding of the s3gaze C API (bindings/c/include/s3gaze.h) by P/Invoke.
// No Unity types: it compiles with mono's mcs and in Unity (drop it into Assets/, with the
// native library as a plug-in: libs3gaze.so, s3gaze.dll or libs3gaze.dylib).
//
//   using (var s = S3Gaze.Session.Open("scene.json", new S3Gaze.Options { Seed = 1 })) {
//     s.PushF32(0, samples, 48000);            // per agent, as audio arrives
//     int n = s.Pull(frames);                  // frames.Length >= n * s.AgentCount
//   }
//
// Frames are in the library's frame (right-handed, Y up, characters face +Z, radians);
// S3Gaze.UnityFrame converts to Unity's left-handed Y-up frame (see its comment).
// Thread rule (the C API's): a session is used by one thread at a time.
using System;
using System.Runtime.InteropServices;
using System.Text;

namespace S3Gaze {

public enum Status {
  Ok = 0, InvalidArgument = 1, BadInput = 2, IoError = 3, Capacity = 4, QueueFull = 5,
  NonFinite = 6, OutOfRange = 7, State = 8, NoMemory = 9, Internal = 10
}

public enum StallRule { Wait = 0, Silence = 1 }

public enum TagKind {
  AvertUp = 0, AvertDown, AvertLeft, AvertRight, NoAversion, Aversion, LookAt,
  Nod, Shake, Tilt, EyeRoll, LookUp
}

/// One frame of one agent (s3gaze_frame, 60 bytes). Angles in radians.
[StructLayout(LayoutKind.Sequential, Pack = 4)]
public struct Frame {
  public float HeadPitch, HeadYaw, HeadRoll;
  public float EyeLeftPitch, EyeLeftYaw;
  public float EyeRightPitch, EyeRightYaw;
  public float LookAtX, LookAtY, LookAtZ;
  public float PAvert;
  public float Blink;
  public float Speech;
  public int State;   // 0 focus on the partner, 1 averted
  public int Target;  // index into Session.TargetName, -1 none
}

[StructLayout(LayoutKind.Sequential)]
internal struct NativeOptions {
  public uint struct_size;
  public double fps;
  public ulong seed;
  [MarshalAs(UnmanagedType.ByValArray, SizeConst = 8)] public int[] sample_rate;
  public double queue_seconds;
  public int stall_rule;
  public double max_lag_seconds;
  public uint word_capacity;
  public uint tag_capacity;
  public int pad_tracks;
  public int face_scan;  // minor ABI 3 (the 104-byte layout)
  public int low_latency;
}

[StructLayout(LayoutKind.Sequential)]
internal struct NativeTag {
  public int kind, agent, target_hotspot, target_agent;
  public double start_s, end_s;
  public float amplitude_deg, duration_s;
}

/// Session options (the defaults of s3gaze_options_init).
public class Options {
  public double Fps = 0;            // 0: the scene's
  public ulong Seed = 1;
  public int[] SampleRates = null;  // per agent, 0 = 16000
  public double QueueSeconds = 4.0;
  public StallRule Stall = StallRule.Wait;
  public double MaxLagSeconds = 0.5;
  public uint WordCapacity = 4096, TagCapacity = 256;
  public bool PadTracks = false;
  /// Face scanning (default on): in focus on the partner the fixations move about the partner's
  /// face (eyes, between them, toward the mouth); false holds the partner's eye midpoint (the
  /// tool's --no-face-scan). Off needs a library of minor ABI 3.
  public bool FaceScan = true;
}

public class S3GazeException : Exception {
  public readonly Status Code;
  public S3GazeException(Status code, string message) : base(message) { Code = code; }
}

internal static class Native {
  const string Lib = "s3gaze";
  [DllImport(Lib)] public static extern uint s3gaze_abi_version();
  [DllImport(Lib)] public static extern IntPtr s3gaze_version();
  [DllImport(Lib)] public static extern IntPtr s3gaze_last_error();
  [DllImport(Lib)] public static extern double s3gaze_latency_seconds();
  [DllImport(Lib)] public static extern void s3gaze_options_init(ref NativeOptions o);
  [DllImport(Lib)] public static extern int s3gaze_options_init_sized(ref NativeOptions o, uint size);
  [DllImport(Lib)] public static extern int s3gaze_session_open(byte[] path, ref NativeOptions o, out IntPtr s);
  [DllImport(Lib)] public static extern int s3gaze_session_from_json(byte[] text, byte[] baseDir, byte[] name, ref NativeOptions o, out IntPtr s);
  [DllImport(Lib)] public static extern void s3gaze_session_close(IntPtr s);
  [DllImport(Lib)] public static extern UIntPtr s3gaze_agent_count(IntPtr s);
  [DllImport(Lib)] public static extern double s3gaze_fps(IntPtr s);
  [DllImport(Lib)] public static extern IntPtr s3gaze_agent_name(IntPtr s, UIntPtr a);
  [DllImport(Lib)] public static extern UIntPtr s3gaze_target_count(IntPtr s);
  [DllImport(Lib)] public static extern IntPtr s3gaze_target_name(IntPtr s, UIntPtr i);
  [DllImport(Lib)] public static extern UIntPtr s3gaze_media_samples(IntPtr s);
  [DllImport(Lib)] public static extern UIntPtr s3gaze_frame_count_for(IntPtr s, UIntPtr samples, int rate);
  [DllImport(Lib)] public static extern int s3gaze_animate(IntPtr s, IntPtr audio, [Out] Frame[] o, UIntPtr cap, out UIntPtr frames);
  [DllImport(Lib)] public static extern int s3gaze_stream_reset(IntPtr s);
  [DllImport(Lib)] public static extern int s3gaze_push_f32(IntPtr s, UIntPtr a, float[] x, UIntPtr n, int rate);
  [DllImport(Lib)] public static extern int s3gaze_push_i16(IntPtr s, UIntPtr a, short[] x, UIntPtr n, int rate);
  [DllImport(Lib)] public static extern int s3gaze_push_word(IntPtr s, UIntPtr a, double t0, double t1, int ends);
  [DllImport(Lib)] public static extern int s3gaze_push_tag(IntPtr s, ref NativeTag t);
  [DllImport(Lib)] public static extern int s3gaze_pull(IntPtr s, [Out] Frame[] o, UIntPtr max, out UIntPtr frames);
  [DllImport(Lib)] public static extern UIntPtr s3gaze_frames_ready(IntPtr s);
  [DllImport(Lib)] public static extern int s3gaze_stream_finish(IntPtr s);
  [DllImport(Lib)] public static extern int s3gaze_export(IntPtr s, Frame[] f, UIntPtr n, byte[] path, byte[] format);
  [DllImport(Lib)] public static extern int s3gaze_read_wav(byte[] path, out IntPtr samples, out UIntPtr n, out int rate);
  [DllImport(Lib)] public static extern void s3gaze_free(IntPtr p);
  // minor ABI 1: a scene that changes while live
  [DllImport(Lib)] public static extern uint s3gaze_abi_minor();
  [DllImport(Lib)] public static extern int s3gaze_set_agent_pose(IntPtr s, UIntPtr agent, double t, float[] position, float[] facing);
  [DllImport(Lib)] public static extern int s3gaze_set_hotspot(IntPtr s, UIntPtr hotspot, double t, float[] position, float salience);
  [DllImport(Lib)] public static extern double s3gaze_next_scene_time(IntPtr s);
  // minor ABI 2: eyelids that follow the eyes
  [DllImport(Lib)] public static extern int s3gaze_frame_lids(ref Frame f, [Out] float[] lids);

  public static byte[] Utf8(string s) { return s == null ? null : Encoding.UTF8.GetBytes(s + "\0"); }
  public static string Str(IntPtr p) {
    if (p == IntPtr.Zero) return null;
    int n = 0;
    while (Marshal.ReadByte(p, n) != 0) ++n;
    var b = new byte[n];
    Marshal.Copy(p, b, 0, n);
    return Encoding.UTF8.GetString(b);
  }
  public static void Check(int code) {
    if (code != 0) throw new S3GazeException((Status)code, Str(s3gaze_last_error()));
  }
  public static NativeOptions Make(Options o) {
    var n = new NativeOptions { sample_rate = new int[8] };
    o = o ?? new Options();
    bool sized = true;
    try {
      Check(s3gaze_options_init_sized(ref n, (uint)Marshal.SizeOf(typeof(NativeOptions))));
    } catch (EntryPointNotFoundException) {
      sized = false;  // a library before minor ABI 3: its 96-byte layout, face scanning always on
      s3gaze_options_init(ref n);
      if (!o.FaceScan) throw new S3GazeException(Status.InvalidArgument, "Options.FaceScan = false needs a library of minor ABI 3");
    }
    if (n.sample_rate == null) n.sample_rate = new int[8];
    n.fps = o.Fps;
    n.seed = o.Seed;
    if (o.SampleRates != null) for (int i = 0; i < o.SampleRates.Length && i < 8; ++i) n.sample_rate[i] = o.SampleRates[i];
    n.queue_seconds = o.QueueSeconds;
    n.stall_rule = (int)o.Stall;
    n.max_lag_seconds = o.MaxLagSeconds;
    n.word_capacity = o.WordCapacity;
    n.tag_capacity = o.TagCapacity;
    n.pad_tracks = o.PadTracks ? 1 : 0;
    if (sized) n.face_scan = o.FaceScan ? 1 : 0;
    return n;
  }
}

/// A session (s3gaze_session): a scene, offline animation and one stream.
public sealed class Session : IDisposable {
  IntPtr h;
  public const uint AbiVersion = 1;
  public readonly int AgentCount;
  public readonly double Fps;

  Session(IntPtr handle) {
    h = handle;
    AgentCount = (int)Native.s3gaze_agent_count(h);
    Fps = Native.s3gaze_fps(h);
  }

  static void CheckAbi() {
    uint abi = Native.s3gaze_abi_version();
    if (abi != AbiVersion) throw new S3GazeException(Status.State, "s3gaze library ABI " + abi + ", this binding needs " + AbiVersion);
  }
  public static string Version { get { return Native.Str(Native.s3gaze_version()); } }
  /// The loaded library's minor ABI version (0 for libraries older than s3gaze_abi_minor).
  public static uint AbiMinor {
    get {
      try { return Native.s3gaze_abi_minor(); } catch (EntryPointNotFoundException) { return 0; }
    }
  }
  public static double LatencySeconds { get { return Native.s3gaze_latency_seconds(); } }

  /// From a scene file (its WAVs, transcripts and script are loaded).
  public static Session Open(string scenePath, Options o = null) {
    CheckAbi();
    var n = Native.Make(o);
    IntPtr s;
    Native.Check(Native.s3gaze_session_open(Native.Utf8(scenePath), ref n, out s));
    return new Session(s);
  }
  /// From scene JSON text; media paths relative to baseDir.
  public static Session FromJson(string json, string baseDir = null, Options o = null) {
    CheckAbi();
    var n = Native.Make(o);
    IntPtr s;
    Native.Check(Native.s3gaze_session_from_json(Native.Utf8(json), Native.Utf8(baseDir), Native.Utf8("<json>"), ref n, out s));
    return new Session(s);
  }

  public string AgentName(int a) { return Native.Str(Native.s3gaze_agent_name(h, (UIntPtr)a)); }
  public int TargetCount { get { return (int)Native.s3gaze_target_count(h); } }
  public string TargetName(int i) { return Native.Str(Native.s3gaze_target_name(h, (UIntPtr)i)); }

  /// Offline: the scene's own audio, all frames (frame-major, AgentCount per frame).
  public Frame[] Animate() {
    int n = (int)Native.s3gaze_frame_count_for(h, Native.s3gaze_media_samples(h), 16000);
    var f = new Frame[n * AgentCount];
    UIntPtr got;
    Native.Check(Native.s3gaze_animate(h, IntPtr.Zero, f, (UIntPtr)n, out got));
    if ((int)got != n) Array.Resize(ref f, (int)got * AgentCount);
    return f;
  }

  public void Reset() { Native.Check(Native.s3gaze_stream_reset(h)); }
  /// Queues audio of one agent at its declared rate. Returns false when the queue is full
  /// (StallRule.Wait: push the other agents or pull frames, then retry); throws on errors.
  public bool PushF32(int agent, float[] samples, int sampleRate) {
    return Push(Native.s3gaze_push_f32(h, (UIntPtr)agent, samples, (UIntPtr)samples.Length, sampleRate));
  }
  public bool PushI16(int agent, short[] samples, int sampleRate) {
    return Push(Native.s3gaze_push_i16(h, (UIntPtr)agent, samples, (UIntPtr)samples.Length, sampleRate));
  }
  /// The first `count` samples of a reused buffer (no allocation per block).
  public bool PushF32(int agent, float[] samples, int count, int sampleRate) {
    if (count < 0 || count > samples.Length) throw new ArgumentOutOfRangeException("count");
    return Push(Native.s3gaze_push_f32(h, (UIntPtr)agent, samples, (UIntPtr)count, sampleRate));
  }
  static bool Push(int code) {
    if (code == (int)Status.QueueFull) return false;
    Native.Check(code);
    return true;
  }
  public void PushWord(int agent, double start, double end, bool endsSentence) {
    Native.Check(Native.s3gaze_push_word(h, (UIntPtr)agent, start, end, endsSentence ? 1 : 0));
  }
  public void PushTag(TagKind kind, int agent, double start, double end, int targetHotspot = -1, int targetAgent = -1) {
    var t = new NativeTag { kind = (int)kind, agent = agent, target_hotspot = targetHotspot, target_agent = targetAgent,
                            start_s = start, end_s = end };
    Native.Check(Native.s3gaze_push_tag(h, ref t));
  }
  /// Copies ready frames into buf (capacity buf.Length / AgentCount frames); returns how many.
  public int Pull(Frame[] buf) {
    UIntPtr got;
    Native.Check(Native.s3gaze_pull(h, buf, (UIntPtr)(buf.Length / AgentCount), out got));
    return (int)got;
  }
  public int FramesReady { get { return (int)Native.s3gaze_frames_ready(h); } }

  // A scene that changes while live (minor ABI 1; docs/engines.md): each call appends a key at
  // stream time t (seconds of pushed audio) to the item's keys, as agents[].keys / hotspots[].keys
  // in a scene file; a key given before the stream decides past the previous key gives the frames
  // of the same keys at init bit for bit. Errors throw S3GazeException (nothing changed):
  // InvalidArgument (unknown index, zero facing), OutOfRange (time going backwards, salience
  // above 1), Capacity (key list full), NonFinite, State (no stream).
  static void NeedMinor1(string name) {
    if (AbiMinor < 1) throw new S3GazeException(Status.State, name + ": the loaded libs3gaze is older than minor ABI version 1");
  }
  static void Check3(float[] v, string name) {
    if (v == null || v.Length != 3) throw new ArgumentException(name + " must hold 3 floats (x, y, z)", name);
  }
  /// The agent's eye midpoint `position` and `facing` direction (world, metres) at time t.
  public void SetAgentPose(int agent, double t, float[] position, float[] facing) {
    NeedMinor1("SetAgentPose");
    Check3(position, "position");
    Check3(facing, "facing");
    Native.Check(Native.s3gaze_set_agent_pose(h, (UIntPtr)agent, t, position, facing));
  }
  /// Hotspot `hotspot` (0-based among the scene's hotspots) at `position` (null: the previous
  /// key's) with `salience` 0..1 (negative: the previous key's) at time t.
  public void SetHotspot(int hotspot, double t, float[] position, float salience = -1f) {
    NeedMinor1("SetHotspot");
    if (position != null) Check3(position, "position");
    Native.Check(Native.s3gaze_set_hotspot(h, (UIntPtr)hotspot, t, position, salience));
  }
  /// Upper-lid closure of the frame's left and right eye (minor ABI 2): 0 the level-gaze lid,
  /// 1 closed, negative raised; the lid follows the eye's pitch and includes the blink
  /// (docs/output-formats.md, "Eyelids"). ARKit: eyeBlink = max(0, lid), eyeWide = max(0, -lid) / 0.56.
  public static void FrameLids(Frame f, float[] lids) {
    if (AbiMinor < 2) throw new S3GazeException(Status.State, "FrameLids: the loaded libs3gaze is older than minor ABI version 2");
    if (lids == null || lids.Length < 2) throw new ArgumentException("lids must hold 2 floats (left, right)", "lids");
    Native.Check(Native.s3gaze_frame_lids(ref f, lids));
  }
  /// Earliest time SetAgentPose / SetHotspot accept (the decided time; trails the audio by
  /// LatencySeconds).
  public double NextSceneTime {
    get { NeedMinor1("NextSceneTime"); return Native.s3gaze_next_scene_time(h); }
  }
  /// Ends the stream; returns false if frames must be pulled first (then call it again).
  public bool Finish() {
    int code = Native.s3gaze_stream_finish(h);
    if (code == (int)Status.QueueFull) return false;
    Native.Check(code);
    return true;
  }
  public void Export(Frame[] frames, string path, string format = null) {
    Native.Check(Native.s3gaze_export(h, frames, (UIntPtr)(frames.Length / AgentCount), Native.Utf8(path), Native.Utf8(format)));
  }

  /// A WAV at its own rate (channels averaged), samples in [-1, 1].
  public static float[] ReadWav(string path, out int sampleRate) {
    IntPtr p;
    UIntPtr n;
    Native.Check(Native.s3gaze_read_wav(Native.Utf8(path), out p, out n, out sampleRate));
    var x = new float[(int)n];
    if ((int)n > 0) Marshal.Copy(p, x, 0, (int)n);
    Native.s3gaze_free(p);
    return x;
  }

  public void Dispose() {
    if (h != IntPtr.Zero) Native.s3gaze_session_close(h);
    h = IntPtr.Zero;
    GC.SuppressFinalize(this);
  }
  ~Session() { if (h != IntPtr.Zero) Native.s3gaze_session_close(h); }
}

/// Conversion to Unity's frame, without Unity types (floats in, floats out).
///
/// s3gaze is right-handed with Y up and a character facing +Z (its left is +X); Unity is
/// left-handed with Y up and a character facing +Z (its right is +X). Mirroring X maps one onto
/// the other: a point (x, y, z) becomes (-x, y, z), and a rotation R becomes M R M with
/// M = diag(-1, 1, 1), i.e. the quaternion (x, y, z, w) becomes (x, -y, -z, w). For the
/// head's R = Ry(yaw) Rx(pitch) Rz(roll) this is Ry(-yaw) Rx(pitch) Rz(-roll), which is Unity's
/// Quaternion.Euler(pitch, -yaw, -roll) (Unity applies Z, then X, then Y). Eyes likewise:
/// Quaternion.Euler(pitch, -yaw, 0), local to the head bone's rest pose.
public static class UnityFrame {
  const float Deg = 57.29577951308232f;
  /// Head local rotation as Unity Euler angles in degrees (for Quaternion.Euler(x, y, z)).
  public static void HeadEuler(Frame f, out float x, out float y, out float z) {
    x = f.HeadPitch * Deg;
    y = -f.HeadYaw * Deg;
    z = -f.HeadRoll * Deg;
  }
  public static void EyeLeftEuler(Frame f, out float x, out float y) { x = f.EyeLeftPitch * Deg; y = -f.EyeLeftYaw * Deg; }
  public static void EyeRightEuler(Frame f, out float x, out float y) { x = f.EyeRightPitch * Deg; y = -f.EyeRightYaw * Deg; }
  /// A point of the s3gaze world (e.g. the look-at point) in Unity world coordinates.
  public static void Point(float x, float y, float z, out float ux, out float uy, out float uz) { ux = -x; uy = y; uz = z; }
  public static void LookAt(Frame f, out float ux, out float uy, out float uz) { Point(f.LookAtX, f.LookAtY, f.LookAtZ, out ux, out uy, out uz); }
  /// A rotation quaternion (x, y, z, w) of the s3gaze frame as a Unity quaternion.
  public static void Rotation(double x, double y, double z, double w, out float ux, out float uy, out float uz, out float uw) {
    ux = (float)x; uy = (float)-y; uz = (float)-z; uw = (float)w;
  }
  /// s3gaze's head quaternion: Ry(yaw) Rx(pitch) Rz(roll), radians (the exporters' head_quat).
  public static void HeadQuaternion(Frame f, out double x, out double y, out double z, out double w) {
    double cy = Math.Cos(f.HeadYaw / 2), sy = Math.Sin(f.HeadYaw / 2);
    double cp = Math.Cos(f.HeadPitch / 2), sp = Math.Sin(f.HeadPitch / 2);
    double cr = Math.Cos(f.HeadRoll / 2), sr = Math.Sin(f.HeadRoll / 2);
    // q = qy * qx * qz
    double ax = cy * sp, ay = sy * cp, az = -sy * sp, aw = cy * cp;  // qy * qx
    x = ax * cr + ay * sr;
    y = ay * cr - ax * sr;
    z = aw * sr + az * cr;
    w = aw * cr - az * sr;
  }
}

}  // namespace S3Gaze
