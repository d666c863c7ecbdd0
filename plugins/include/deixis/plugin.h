/* Deixis plugin ABI. This is the only header a plugin includes from the host.
 *
 * Negotiation (after OpenXR's loader and Godot's GDExtension):
 *   1. The host dlopen()s the library with RTLD_NOW | RTLD_LOCAL and looks up the single
 *      entry point DX_PLUGIN_ENTRY_NAME ("dx_plugin_negotiate").
 *   2. It calls it with a dx_negotiate_request (the ABI versions the host speaks, and
 *      get_proc for host functions by name) and a dx_plugin_info to fill in.
 *   3. The plugin checks the versions, fills dx_plugin_info (name, version, kind, the ABI
 *      version it chose, and its function tables) and returns DX_OK.
 *   4. The host calls info.init(host, &state). Animation plugins register their operations
 *      there through the host function "dx_register_operation".
 *   5. At unload the host calls info.shutdown(state), then dlclose().
 *
 * Rules: every struct starts with struct_size (set by whoever fills it, so either side can
 * detect an older or newer layout); only plain data and opaque handles cross the boundary;
 * whoever allocates memory frees it (the host passes caller-owned buffers in, the plugin
 * never hands out memory the host must free). Strings are UTF-8, NUL-terminated, and stay
 * valid only for the call unless stated otherwise. Plugins must not throw across the ABI.
 */
#ifndef DEIXIS_PLUGIN_H
#define DEIXIS_PLUGIN_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define DX_ABI_VERSION 2u  /* 2: device ABI v2 (docs/plugins.md); hosts speak 1..2 */
#define DX_PLUGIN_ENTRY_NAME "dx_plugin_negotiate"

#if defined(_WIN32)
#define DX_PLUGIN_EXPORT __declspec(dllexport)
#else
#define DX_PLUGIN_EXPORT __attribute__((visibility("default")))
#endif

typedef enum dx_result {
  DX_OK = 0,
  DX_ERROR = 1,            /* generic failure; see the message passed back */
  DX_ABI_MISMATCH = 2,     /* no ABI version in common */
  DX_INVALID_ARGUMENT = 3, /* a struct_size too small, a null pointer, a bad value */
  DX_NOT_FOUND = 4,        /* a name that is not registered */
  DX_ALREADY_EXISTS = 5,   /* a name registered twice */
  DX_BUFFER_TOO_SMALL = 6, /* a caller-owned output buffer cannot hold the result */
  DX_DEVICE_LOST = 7,      /* the device was unplugged or stopped answering */
  DX_NOT_SUPPORTED = 8,    /* since v2: an unknown command or a feature the plugin lacks */
  DX_CHANNELS_CHANGED = 9  /* since v2: read succeeded and the channel list changed */
} dx_result;

typedef enum dx_plugin_kind {
  DX_PLUGIN_KIND_DEVICE = 1,
  DX_PLUGIN_KIND_ANIMATION = 2
} dx_plugin_kind;

typedef enum dx_log_level { DX_LOG_DEBUG = 0, DX_LOG_INFO = 1, DX_LOG_WARN = 2, DX_LOG_ERROR = 3 } dx_log_level;

/* Opaque handles. */
typedef struct dx_host_t* dx_host;         /* the host's context, passed back to host functions */
typedef struct dx_device_t* dx_device;     /* an open device, owned by the device plugin */

typedef void (*dx_void_fn)(void);
/* Looks up a host function by name; NULL when the host has none of that name. */
typedef dx_void_fn (*dx_get_host_proc_fn)(const char* name);

/* ---------------------------------------------------------------------------------------- */
/* Host functions, looked up through dx_get_host_proc_fn. Each name below is stable.        */

/* "dx_log" */
typedef void (*dx_log_fn)(dx_host host, dx_log_level level, const char* message);

/* An operation: a named function on plain-data argument and result structs. The structs of
 * each operation name are defined below (ops section); both start with struct_size.
 * `error` is a caller-owned buffer of error_capacity bytes for a one-line reason. */
typedef dx_result (*dx_operation_fn)(void* user_data, const void* args, void* results,
                                     char* error, size_t error_capacity);

typedef struct dx_operation_desc {
  uint32_t struct_size;
  const char* name;         /* e.g. "ik.arm"; copied by the host */
  uint32_t version;         /* version of this operation's args/results layout */
  dx_operation_fn invoke;
  void* user_data;          /* passed back to invoke; owned by the plugin */
} dx_operation_desc;

/* "dx_register_operation": DX_ALREADY_EXISTS when another plugin registered the name. */
typedef dx_result (*dx_register_operation_fn)(dx_host host, const dx_operation_desc* desc);
/* "dx_find_operation": fills *out (struct_size set by the caller) or returns DX_NOT_FOUND.
 * Lets one plugin use another's operation, e.g. blend.inverse calling ik.arm. */
typedef dx_result (*dx_find_operation_fn)(dx_host host, const char* name, dx_operation_desc* out);

/* ---------------------------------------------------------------------------------------- */
/* Device plugins (after Monado's xrt_device and VRPN): a device delivers timestamped samples */
/* on typed channels. Fields and functions marked "since v2" exist only when the agreed ABI   */
/* version is 2 or more (docs/plugins.md, "Device ABI").                                     */

typedef enum dx_channel_type {
  DX_CHANNEL_ORIENTATION = 1,   /* unit quaternion x, y, z, w in the sensor's frame convention */
  DX_CHANNEL_ANALOG = 2,        /* a vector of floats, e.g. glove flexion in [0, 1] */
  DX_CHANNEL_BUTTON = 3,        /* command events: code + pressed */
  DX_CHANNEL_ACCELEROMETER = 4, /* since v2: raw vector x, y, z in data.vector, units "m/s^2" */
  DX_CHANNEL_GYROSCOPE = 5,     /* since v2: raw vector, units "rad/s" */
  DX_CHANNEL_MAGNETOMETER = 6   /* since v2: raw vector, units "uT" */
} dx_channel_type;

typedef enum dx_device_status {
  DX_DEVICE_CLOSED = 0,
  DX_DEVICE_CONNECTING = 1, /* reset / sync in progress */
  DX_DEVICE_STREAMING = 2,
  DX_DEVICE_STALLED = 3,    /* the watchdog saw no valid sample for too long */
  DX_DEVICE_FAILED = 4      /* unplugged or unrecoverable; see the reason */
} dx_device_status;

#define DX_NAME_CAPACITY 64
#define DX_ANALOG_CAPACITY 32
#define DX_UNITS_CAPACITY 16    /* since v2 */

typedef struct dx_channel_info {
  uint32_t struct_size;
  uint32_t index;
  dx_channel_type type;
  uint32_t analog_count;          /* DX_CHANNEL_ANALOG: values per sample */
  char name[DX_NAME_CAPACITY];    /* e.g. "spine", "head", "right_upper_arm", "glove" */
  char frame[DX_NAME_CAPACITY];   /* orientation frame convention, e.g. "ned", "enu", "y_up" */
  float rate_hz;                  /* nominal sample rate */
  /* since v2 */
  char units[DX_UNITS_CAPACITY];  /* of the values: "m/s^2", "rad/s", "uT", "" when unitless */
} dx_channel_info;

/* The end of dx_channel_info in ABI 1 (148 bytes): a v1 plugin sets struct_size to this. */
#define DX_CHANNEL_INFO_V1_SIZE ((uint32_t)offsetof(dx_channel_info, units))

/* The payload of a sample; which member is valid follows the channel type. */
typedef union dx_sample_data {
  float orientation[4];           /* DX_CHANNEL_ORIENTATION: x, y, z, w */
  struct { uint32_t count; float values[DX_ANALOG_CAPACITY]; } analog; /* DX_CHANNEL_ANALOG */
  struct { uint32_t code; uint32_t pressed; } button;                  /* DX_CHANNEL_BUTTON */
  float vector[3];                /* since v2: accelerometer, gyroscope, magnetometer x, y, z */
} dx_sample_data;

/* dx_sample.flags (since v2). */
#define DX_SAMPLE_INTERPOLATED 0x1u  /* filled in by the driver, not measured */
#define DX_SAMPLE_CLIPPED 0x2u       /* a value hit the sensor's range */
#define DX_SAMPLE_UNCALIBRATED 0x4u  /* raw values, calibration missing or in progress */
/* dx_sample.quality (since v2): 0 (useless) .. 1 (best), or this when the device cannot tell. */
#define DX_QUALITY_UNKNOWN (-1.0f)

/* A sample as ABI 1 laid it out (160 bytes). An ABI 1 plugin writes arrays of this type;
 * the host converts them (docs/plugins.md). */
typedef struct dx_sample_v1 {
  uint32_t struct_size;
  uint32_t channel;
  dx_channel_type type;
  uint64_t timestamp_ns;          /* monotonic, host clock domain */
  dx_sample_data data;
} dx_sample_v1;

typedef struct dx_sample {
  uint32_t struct_size;
  uint32_t channel;
  dx_channel_type type;
  uint64_t timestamp_ns;          /* monotonic, host clock domain */
  dx_sample_data data;
  /* since v2 */
  uint64_t sequence;              /* frame number: all readings of one frame, across channels, share it */
  uint64_t device_time_ns;        /* the device's own clock; 0 when it has none */
  uint32_t flags;                 /* DX_SAMPLE_* bits */
  float quality;                  /* 0..1, or DX_QUALITY_UNKNOWN */
} dx_sample;

/* A configuration key a device plugin understands (since v2). Strings are static, owned by
 * the plugin and valid while it is loaded. */
typedef struct dx_config_key {
  uint32_t struct_size;           /* set by the host to the size it allocated */
  const char* name;               /* e.g. "port" */
  const char* type;               /* "int", "float", "string", "path", "bool" or "a|b|c" (one of) */
  const char* default_value;      /* as written in a config string; "" when there is none */
  const char* description;        /* one line */
} dx_config_key;

typedef struct dx_device_api {
  uint32_t struct_size;
  /* Opens a device from a config string (e.g. "port=/dev/ttyUSB0 baud=115200"). On failure
   * writes the reason into error. DX_INVALID_ARGUMENT means the config is wrong (the host does
   * not retry); any other error may be retried later (hardware absent, port busy). */
  dx_result (*open)(void* plugin_state, const char* config, dx_device* out_device,
                    char* error, size_t error_capacity);
  void (*close)(dx_device device);
  dx_device_status (*status)(dx_device device, char* reason, size_t reason_capacity);
  uint32_t (*channel_count)(dx_device device);
  dx_result (*channel_info)(dx_device device, uint32_t index, dx_channel_info* out);
  /* Drains pending samples into the caller's array; never blocks longer than timeout_ms.
   * The array's element type follows the agreed ABI version: dx_sample_v1 in ABI 1,
   * dx_sample in ABI 2 (out_samples[0].struct_size, set by the host, says which).
   * Since v2 it may return DX_CHANNELS_CHANGED instead of DX_OK: the samples written are
   * valid, and the channel list changed (e.g. a Nunchuk plugged into a Wii remote); the host
   * re-reads channel_count/channel_info before it looks at them. */
  dx_result (*read)(dx_device device, dx_sample* out_samples, uint32_t capacity,
                    uint32_t* out_count, uint32_t timeout_ms);
  /* since v2; each may be NULL (the host then treats the feature as absent) */
  /* Sends a host -> device command, e.g. "leds" "1 0 0 1", "rumble" "0.2", "tare" "",
   * "set_rate" "200", "calibrate" "". Writes a one-line reply (or reason). An unknown command
   * returns DX_NOT_SUPPORTED with a reason in reply. */
  dx_result (*command)(dx_device device, const char* name, const char* args, char* reply,
                       size_t reply_capacity);
  /* The config keys open() understands, for `deixis devices`. */
  uint32_t (*config_key_count)(void* plugin_state);
  dx_result (*config_key)(void* plugin_state, uint32_t index, dx_config_key* out);
  /* Cheap check, without opening: is the hardware of this config there (e.g. the serial port
   * path exists)? 1 yes, 0 no, -1 cannot tell. Lets the host retry quickly when it returns
   * while full reopen attempts back off. */
  int32_t (*present)(void* plugin_state, const char* config);
} dx_device_api;

/* The end of dx_device_api in ABI 1 (56 bytes). */
#define DX_DEVICE_API_V1_SIZE ((uint32_t)offsetof(dx_device_api, command))

/* ---------------------------------------------------------------------------------------- */
/* Negotiation.                                                                              */

typedef struct dx_negotiate_request {
  uint32_t struct_size;
  uint32_t min_abi_version;       /* the host speaks [min, max] */
  uint32_t max_abi_version;
  dx_get_host_proc_fn get_host_proc;
} dx_negotiate_request;

typedef struct dx_host_info {
  uint32_t struct_size;
  uint32_t abi_version;           /* the version agreed in negotiation */
  dx_host host;
  dx_get_host_proc_fn get_host_proc;
} dx_host_info;

typedef struct dx_plugin_info {
  uint32_t struct_size;           /* set by the host to the size it allocated */
  uint32_t abi_version;           /* set by the plugin: the version it chose */
  dx_plugin_kind kind;
  const char* name;               /* static strings owned by the plugin */
  const char* version;
  /* Creates the plugin's state. On failure writes a reason into error. */
  dx_result (*init)(const dx_host_info* host, void** out_state, char* error, size_t error_capacity);
  void (*shutdown)(void* state);
  const dx_device_api* device;    /* DX_PLUGIN_KIND_DEVICE only, else NULL */
} dx_plugin_info;

typedef dx_result (*dx_plugin_negotiate_fn)(const dx_negotiate_request* request, dx_plugin_info* out_info);

/* Every plugin defines exactly this function:
 *   DX_PLUGIN_EXPORT dx_result dx_plugin_negotiate(const dx_negotiate_request*, dx_plugin_info*);
 */

/* ---------------------------------------------------------------------------------------- */
/* Operations: argument and result structs per operation name.                               */
/* Shared plain-data views. Quaternions are x, y, z, w; vectors x, y, z; metres unless noted. */

typedef struct dx_vec3 { float x, y, z; } dx_vec3;
typedef struct dx_quat { float x, y, z, w; } dx_quat;

/* A skeleton: joint_count joints, parents first (parents[i] < i, -1 for roots). */
typedef struct dx_skeleton_view {
  uint32_t joint_count;
  const int32_t* parents;
  const dx_vec3* rest_translations;
  const dx_quat* rest_rotations;
  const dx_vec3* rest_scales;     /* may be NULL for unit scale */
  const char* const* joint_names;
} dx_skeleton_view;

/* A motion: frame_count frames of joint_count local rotations (frame-major) plus a root
 * translation per frame. */
typedef struct dx_motion_view {
  uint32_t frame_count;
  uint32_t joint_count;
  float frame_rate;
  const dx_vec3* root_translations;
  const dx_quat* rotations;
} dx_motion_view;

/* A caller-owned output motion buffer; capacities in elements. */
typedef struct dx_motion_buffer {
  uint32_t frame_capacity;
  uint32_t joint_count;
  dx_vec3* root_translations;
  dx_quat* rotations;
  uint32_t frame_count;           /* written by the operation */
  float frame_rate;               /* written by the operation */
} dx_motion_buffer;

/* "ik.arm" (plugins/ik, version 2): analytical 7-DoF arm IK with an explicit swivel angle
 * (docs/ik.md). Returns new local rotations for the three arm joints; writes no pose.
 * Version 2 appended elbow_hinge and widen_limits_to_reference to the args; a version-1
 * caller's smaller struct_size (DX_IK_ARM_ARGS_V1_SIZE) is accepted and then solves with
 * DX_IK_HINGE_CHAIN and the limits as given. */
typedef struct dx_ik_limits {
  uint32_t struct_size;
  uint32_t enabled;               /* 0: no limits */
  float shoulder_swing_max_deg, shoulder_swing_forward_deg, shoulder_swing_up_deg;
  float shoulder_twist_min_deg, shoulder_twist_max_deg;
  float elbow_flexion_min_deg, elbow_flexion_max_deg;
  float wrist_swing_max_deg, wrist_twist_min_deg, wrist_twist_max_deg;
} dx_ik_limits;

typedef struct dx_ik_arm_args {
  uint32_t struct_size;
  dx_skeleton_view skeleton;
  int32_t shoulder, elbow, wrist; /* joint indices: upper arm, lower arm, hand */
  const dx_quat* local_rotations; /* the reference pose, skeleton.joint_count entries */
  dx_vec3 root_translation;
  dx_vec3 goal_position;          /* wrist, model space */
  dx_quat goal_rotation;          /* wrist model rotation */
  uint32_t use_goal_rotation;     /* 0: keep the wrist's reference local rotation */
  float swivel;                   /* radians */
  uint32_t keep_reference_swivel; /* nonzero: the reference pose's swivel, `swivel` ignored */
  const dx_ik_limits* limits;     /* NULL: the humanoid default table */
  uint32_t elbow_hinge;           /* since 2: DX_IK_HINGE_* */
  uint32_t widen_limits_to_reference; /* since 2, nonzero: limits widened to hold the reference */
} dx_ik_arm_args;

#define DX_IK_ARM_ARGS_V1_SIZE ((uint32_t)(offsetof(dx_ik_arm_args, limits) + sizeof(const dx_ik_limits*)))
#define DX_IK_HINGE_CHAIN 0u      /* the hinge guessed from the rest pose; flexion >= 0 about it */
#define DX_IK_HINGE_REFERENCE 1u  /* the reference posture's bend axis: keeps its bend side */

#define DX_IK_REACHED 0u
#define DX_IK_UNREACHABLE 1u      /* closest reachable posture returned */
#define DX_IK_LIMITED 2u          /* no swivel satisfies every limit; least violation used */

typedef struct dx_ik_arm_result {
  uint32_t struct_size;
  uint32_t status;                /* DX_IK_* */
  dx_quat shoulder_rotation, elbow_rotation, wrist_rotation; /* new local rotations */
  float position_error;           /* skeleton units */
  float orientation_error_deg;
  float swivel;                   /* used, radians */
  float swivel_requested;
  uint32_t swivel_adjusted;       /* nonzero: limits moved the swivel */
  float elbow_flexion_deg;
  float limit_violation_deg;
} dx_ik_arm_result;

/* "motion.mirror" (plugins/mirror, version 1): mirrors a motion to the other side
 * (docs/mirroring.md). The output buffer must hold motion.frame_count frames of
 * skeleton.joint_count joints (else DX_BUFFER_TOO_SMALL). */
#define DX_MIRROR_AUTO 0u
#define DX_MIRROR_SWAP 1u         /* swap left/right, negate quaternion x and w */
#define DX_MIRROR_REST_DELTA 2u   /* mirror model-space offsets from the rest pose */

typedef struct dx_mirror_args {
  uint32_t struct_size;
  dx_skeleton_view skeleton;
  dx_motion_view motion;
  uint32_t method;                /* DX_MIRROR_* */
  uint32_t allow_asymmetric_rest; /* nonzero: mirror even when rest positions are not mirrored */
} dx_mirror_args;

typedef struct dx_mirror_result {
  uint32_t struct_size;
  dx_motion_buffer* out;          /* caller-owned */
  uint32_t method_used;           /* DX_MIRROR_SWAP or DX_MIRROR_REST_DELTA */
  uint32_t pair_count;            /* left/right joint pairs found */
} dx_mirror_result;

/* "motion.retarget" (plugins/retarget, version 1): motions of one skeleton onto another by
 * humanoid roles (docs/retargeting.md). Each role's model-space rotation relative to its rest
 * pose is carried over in a common, world-aligned frame (rest poses aligned bone by bone, so a
 * T-pose source drives an A-pose target); joints without a role keep their rest rotation; the
 * root moves the target's hips by the source hips' offset from rest times the ratio of leg
 * lengths. The roles must include hips, both upper arms and both upper and lower legs and
 * feet; out[i] must hold motions[i].frame_count frames of target.joint_count joints. */
typedef struct dx_retarget_role {
  const char* role;               /* VRM 1.0 humanBone name: "hips", "rightUpperArm", ... */
  int32_t source_joint;
  int32_t target_joint;
} dx_retarget_role;

typedef struct dx_retarget_args {
  uint32_t struct_size;
  dx_skeleton_view source;
  dx_skeleton_view target;
  const dx_retarget_role* roles;  /* each role once, each joint once per side */
  uint32_t role_count;
  const dx_motion_view* motions;  /* on source */
  uint32_t motion_count;
} dx_retarget_args;

typedef struct dx_retarget_result {
  uint32_t struct_size;
  dx_motion_buffer* out;          /* caller-owned, motion_count buffers */
  float translation_scale;        /* written: target leg length / source leg length */
  uint32_t roles_used;            /* written: roles that drive a target joint */
} dx_retarget_result;

/* "blend.inverse" (plugins/inverse_blending, version 4): inverse blending of a pointing
 * gesture cluster towards a target (docs/inverse_blending.md). The examples are time-aligned
 * (equal frame counts, one stroke frame); the result is the synthesized motion, corrected by
 * IK at the stroke and faded, plus the weights and errors. Skeleton units throughout.
 * Versions 2 and 3 appended fields to the structs (marked "since 2", "since 3"); an older
 * caller's smaller struct_size (DX_BLEND_INVERSE_ARGS_V1_SIZE / _V2_SIZE,
 * DX_BLEND_INVERSE_RESULTS_V1_SIZE) is accepted and the appended fields are then neither read
 * nor written.
 * Since 3, args.cluster may hold a prepared cluster ("blend.prepare"): the plugin then uses its
 * own copy, prepared once, and ignores skeleton, example_count, examples, stroke_frame, the
 * joint indices, tip_offset and hand_axis of the args. NULL: the cluster is read from the
 * views (copied and prepared on every call).
 * Since 4, the body turns in place towards targets outside the examples' coverage (args.turn,
 * results.turn_deg) and the head looks at the target around the stroke (args.gaze); callers of
 * version 3 and older get neither. */
#define DX_BLEND_OK 0u
#define DX_BLEND_UNREACHABLE 1u
#define DX_BLEND_INSUFFICIENT_EXAMPLES 2u

/* Turning (args.turn, since 4). */
#define DX_BLEND_TURN_AUTO 0u     /* turn when the target is outside the coverage, turn back after */
#define DX_BLEND_TURN_OFF 1u      /* never turn: such targets are insufficient_examples */
#define DX_BLEND_TURN_STAY 2u     /* as AUTO, but stay turned after the stroke */
/* Gaze (args.gaze, since 4). */
#define DX_BLEND_GAZE_ON 0u       /* head (and eyes) look at the target around the stroke */
#define DX_BLEND_GAZE_OFF 1u      /* the examples' own head motion only */

/* The arm IK of the final correction and the weight iteration (args.ik_solver). */
/* The arm IK is always "ik.arm" (version >= 2, found with dx_find_operation), keeping the
 * blend's swivel and elbow bend; the plugin has no solver of its own. */
#define DX_BLEND_IK_BUILTIN 0u    /* the default: the same as DX_BLEND_IK_NOLIMITS */
#define DX_BLEND_IK_LIMITS 1u     /* "ik.arm" with the humanoid limits */
#define DX_BLEND_IK_NOLIMITS 2u   /* "ik.arm" without limits */

typedef struct dx_ray { dx_vec3 origin; dx_vec3 direction; } dx_ray; /* direction unit */

/* A prepared gesture cluster: an opaque handle, allocated by "blend.prepare" and freed by
 * "blend.release" of the same plugin (whoever allocates frees). The plugin keeps its own copy
 * of the cluster, so the caller's views need not outlive the call to blend.prepare. A handle
 * is valid until it is released or the plugin is unloaded (its shutdown frees what is left):
 * release every handle before the host unloads the plugin, and never use one afterwards.
 * Handles may be used from several threads at once; release one only when no call uses it. */
typedef struct dx_blend_cluster_t* dx_blend_cluster;

/* One step of the weight iteration. */
typedef struct dx_blend_iteration {
  float pointing_error_mm;        /* plain blend of this iteration */
  float pointing_error_deg;
  float posture_error_deg;        /* RMS angle between the blended arm and the IK arm */
  float weight_change;            /* L1 change of the weights after this iteration */
} dx_blend_iteration;

typedef struct dx_blend_inverse_args {
  uint32_t struct_size;
  dx_skeleton_view skeleton;
  uint32_t example_count;
  const dx_motion_view* examples;
  uint32_t stroke_frame;
  int32_t clavicle, upper_arm, forearm, hand; /* joint indices; clavicle -1 when none */
  int32_t pointer_base, pointer_tip;          /* index finger joints, -1: use the hand axis */
  int32_t head;                               /* -1 when none */
  dx_vec3 target;                 /* model space */
  float units_per_metre;          /* 0: 1 (metres); 100 for centimetres */
  float cone_half_angle_deg;      /* 0: the default, 45 */
  uint32_t origin;                /* 0: shoulder, 1: eyes (head) */
  float tip_offset;               /* < 0: automatic (see docs) */
  uint32_t max_iterations;        /* 0: 8 */
  /* since 2 */
  uint32_t ik_solver;             /* DX_BLEND_IK_*; 0 (builtin) for version-1 callers */
  dx_vec3 hand_axis;              /* no finger: pointing axis in the hand's frame; zero: the
                                   * forearm->hand bone axis (what version-1 callers get) */
  /* since 3 */
  dx_blend_cluster cluster;       /* from blend.prepare, or NULL: read the views above */
  /* since 4 */
  uint32_t turn;                  /* DX_BLEND_TURN_* */
  uint32_t gaze;                  /* DX_BLEND_GAZE_* */
  /* since 5 */
  const dx_ik_limits* ik_limits;  /* the character's arm limits (their own struct_size, at least
                                   * sizeof(dx_ik_limits)) for ik.arm; NULL: the humanoid table.
                                   * Not read with DX_BLEND_IK_NOLIMITS. */
} dx_blend_inverse_args;
#define DX_BLEND_INVERSE_ARGS_V1_SIZE offsetof(dx_blend_inverse_args, ik_solver)
#define DX_BLEND_INVERSE_ARGS_V2_SIZE offsetof(dx_blend_inverse_args, cluster)
#define DX_BLEND_INVERSE_ARGS_V3_SIZE offsetof(dx_blend_inverse_args, turn)
#define DX_BLEND_INVERSE_ARGS_V4_SIZE offsetof(dx_blend_inverse_args, ik_limits)

typedef struct dx_blend_inverse_results {
  uint32_t struct_size;
  dx_motion_buffer motion;        /* caller-owned, skeleton.joint_count joints */
  float* weights;                 /* caller-owned, example_count entries, may be NULL */
  uint32_t status;                /* DX_BLEND_* */
  char reason[256];
  uint32_t iterations;
  uint32_t cone_widened;
  float cone_half_angle_deg;
  float blend_error_mm, blend_error_deg;
  float final_error_mm, final_error_deg;
  float max_correction_deg;
  float solve_ms;
  /* since 2 */
  float solve_cpu_ms;             /* the solving thread's CPU time */
  dx_vec3 cone_apex;              /* model space */
  dx_vec3 cone_axis;              /* unit, apex towards the target */
  dx_ray final_ray;               /* finger ray of the synthesized motion at the stroke */
  dx_blend_iteration* history;    /* caller-owned, history_capacity entries, may be NULL */
  uint32_t history_capacity;
  uint32_t history_count;         /* written: entries filled (min of iterations, capacity) */
  dx_ray* frame_rays;             /* caller-owned, motion.frame_capacity entries, may be NULL:
                                   * the finger ray at every frame of the synthesized motion */
  /* since 4 */
  float turn_deg;                 /* body yaw at the stroke about +Y (+: to the left); 0: no turn */
  dx_vec3 turn_pivot;             /* a point of the turn's vertical axis, model space */
  uint32_t turn_stepped;          /* nonzero: the feet stayed planted and stepped (else pivoted) */
  float foot_slide_mm;            /* largest horizontal drift of a planted foot during the turn */
  uint32_t gaze_applied;          /* nonzero: the head looks at the target at the stroke */
  float gaze_error_deg;           /* head forward to the target direction at the stroke */
  uint32_t gaze_limited;          /* nonzero: the neck's limits stopped the head short */
} dx_blend_inverse_results;
#define DX_BLEND_INVERSE_RESULTS_V1_SIZE offsetof(dx_blend_inverse_results, solve_cpu_ms)
#define DX_BLEND_INVERSE_RESULTS_V2_SIZE offsetof(dx_blend_inverse_results, turn_deg)

/* "blend.prepare" (plugins/inverse_blending, version 1, since blend.inverse version 3): checks
 * and prepares a cluster once (FK at the stroke, the example rays) for any number of
 * blend.inverse calls with args.cluster set. The cluster fields mean what they mean in
 * dx_blend_inverse_args. */
typedef struct dx_blend_prepare_args {
  uint32_t struct_size;
  dx_skeleton_view skeleton;
  uint32_t example_count;
  const dx_motion_view* examples; /* time-aligned */
  uint32_t stroke_frame;
  int32_t clavicle, upper_arm, forearm, hand, pointer_base, pointer_tip, head; /* as blend.inverse */
  float tip_offset;               /* < 0: automatic */
  dx_vec3 hand_axis;              /* as blend.inverse */
} dx_blend_prepare_args;

typedef struct dx_blend_prepare_results {
  uint32_t struct_size;
  dx_blend_cluster cluster;       /* written: release it with blend.release */
  uint32_t frame_count;           /* written: frames of every example (and of the result) */
  uint32_t joint_count;           /* written */
  uint32_t example_count;         /* written */
} dx_blend_prepare_results;

/* "blend.release" (plugins/inverse_blending, version 1): frees a handle of blend.prepare.
 * NULL is a no-op (DX_OK); a handle this plugin did not hand out, or one already released, is
 * DX_INVALID_ARGUMENT with a reason and touches nothing. */
typedef struct dx_blend_release_args {
  uint32_t struct_size;
  dx_blend_cluster cluster;
} dx_blend_release_args;

typedef struct dx_blend_release_results {
  uint32_t struct_size;
} dx_blend_release_results;

/* "blend.loo" (plugins/inverse_blending, version 2): leave-one-out evaluation of inverse
 * blending against four baselines (docs/inverse_blending.md, `deixis eval loo`). For each
 * example k, every method synthesizes from the other examples towards the point `distance`
 * along k's finger ray at the stroke, and is scored against k. The caller owns the score
 * arrays: method_capacity entries of dx_blend_loo_scores, each array example_count floats;
 * summaries (median, p99...) are the caller's business. */
#define DX_BLEND_LOO_METHOD_COUNT 5u  /* inverse_blending, ik_only, nearest_ik, knn_ik, coordinate_search */

typedef struct dx_blend_loo_args {
  uint32_t struct_size;
  dx_skeleton_view skeleton;
  uint32_t example_count;         /* at least 3 */
  const dx_motion_view* examples; /* time-aligned */
  uint32_t stroke_frame;
  int32_t clavicle, upper_arm, forearm, hand, pointer_base, pointer_tip, head; /* as blend.inverse */
  float units_per_metre;          /* 0: 1 */
  float tip_offset;               /* < 0: automatic */
  uint32_t ik_solver;             /* DX_BLEND_IK_* */
  dx_vec3 hand_axis;              /* as blend.inverse */
  uint32_t compare_joint_count;
  const int32_t* compare_joints;  /* joints whose angles are compared (arm, spine, head) */
  float distance;                 /* skeleton units along each example's finger ray */
} dx_blend_loo_args;

typedef struct dx_blend_loo_scores {
  char method[32];                /* written: e.g. "inverse_blending" */
  float* rms_deg;                 /* caller-owned, example_count entries each: joint-angle RMS */
  float* stroke_rms_deg;          /*   the same at the stroke frame */
  float* final_error_mm;          /*   finger ray to target at the stroke */
  float* solve_ms;                /*   wall clock */
  uint32_t not_ok;                /* written: results whose status was not DX_BLEND_OK */
} dx_blend_loo_scores;

/* Since blend.loo version 2: more scores per method, in a parallel array (results.more). */
typedef struct dx_blend_loo_more_scores {
  float* max_correction_deg;      /* caller-owned, example_count entries: largest angle the final
                                     IK turns an arm joint at the stroke (0 without IK) */
  float* jerk_ratio;              /*   joint jerk RMS of the result / mean of the examples blended */
  uint32_t not_ok_in_coverage;    /* written: not ok although the target lies in the coverage */
} dx_blend_loo_more_scores;

typedef struct dx_blend_loo_results {
  uint32_t struct_size;
  uint32_t method_capacity;       /* entries in methods; at least DX_BLEND_LOO_METHOD_COUNT */
  dx_blend_loo_scores* methods;   /* caller-owned */
  uint32_t method_count;          /* written */
  /* since version 2 (a caller passing DX_BLEND_LOO_RESULTS_V1_SIZE gets none of these): */
  dx_blend_loo_more_scores* more; /* caller-owned, method_capacity entries, or NULL */
  dx_vec3 coverage_axis;          /* written: mean stroke direction from the shoulder */
  float coverage_half_angle_deg;  /* written: largest angle of an example's direction from it */
  float coverage_spread_deg;      /* written: RMS angle of the examples' directions from it */
} dx_blend_loo_results;
#define DX_BLEND_LOO_RESULTS_V1_SIZE offsetof(dx_blend_loo_results, more)

/* "gaze.look" (plugins/inverse_blending, version 1): the head, neck and eyes of a standing
 * character look at a point (a sequence's look_at_camera: the camera's position in the
 * character's model space). The result has frame_count frames at frame_rate, each the pose in
 * frame 0 of args.pose except the gaze joints: turned towards args.point over fade_s, held,
 * and turned back over fade_s (smootherstep), so the first and last frames are the pose as
 * given; the neck's limits and the eye angles are blend.inverse's gaze's
 * (docs/inverse_blending.md, "Gaze"). A skeleton without a head is DX_INVALID_ARGUMENT. */
typedef struct dx_gaze_look_args {
  uint32_t struct_size;
  dx_skeleton_view skeleton;
  dx_motion_view pose;            /* its frame 0 is the standing pose */
  dx_vec3 point;                  /* model space, skeleton units */
  int32_t head;                   /* -1: the humanoid "head" found from the joint names */
  uint32_t frame_count;           /* of the result, 1 or more */
  float frame_rate;               /* of the result, > 0 */
  float fade_s;                   /* each way; < 0: the default, 0.4 s */
} dx_gaze_look_args;

typedef struct dx_gaze_look_results {
  uint32_t struct_size;
  dx_motion_buffer motion;        /* caller-owned: frame_count frames of skeleton.joint_count joints */
  float error_deg;                /* written: head forward to the point's direction while held */
  uint32_t limited;               /* written: nonzero when the neck's limits stopped the head short */
  float correction_deg;           /* written: how far the head turned */
} dx_gaze_look_results;

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* DEIXIS_PLUGIN_H */
