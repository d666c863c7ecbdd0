// Seeds of the file parsers: a tiny skinned, textured, animated model through the glTF
// exporter (.glb and .gltf with a data: URI), hand-written BVH and CSV, content/'s scenarios and
// vests, a recording and a gesture database made through their writers.
#include <sqlite3.h>

#include <algorithm>  // gesture_test_util.hpp uses std::clamp
#include <cstdio>
#include <fstream>
#include <stdexcept>

#include "deixis/asset/gltf_export.hpp"
#include "deixis/asset/scenario.hpp"
#include "deixis/gesture/database.hpp"
#include "deixis/recording/recording.hpp"
#include "gesture/gesture_test_util.hpp"
#include "seeds.hpp"

namespace dx::fuzz {
namespace fs = std::filesystem;

std::vector<uint8_t> read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<uint8_t> text_bytes(std::string_view text) { return {text.begin(), text.end()}; }

void append_record(std::vector<uint8_t>& out, const std::vector<uint8_t>& record) {
  if (record.size() > 255) throw std::length_error("a fuzz record holds at most 255 bytes");
  out.push_back(static_cast<uint8_t>(record.size()));
  out.insert(out.end(), record.begin(), record.end());
}

namespace {

// Two joints, one skinned triangle with a 2x2 texture, a three-frame animation.
Model tiny_model() {
  Model model;
  model.skeleton.joint_names = {"root", "arm"};
  model.skeleton.parents = {-1, 0};
  model.skeleton.rest_local.resize(2);
  model.skeleton.rest_local[1].translation = {0.0f, 0.5f, 0.0f};
  Primitive triangle;
  triangle.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  triangle.normals = {{0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
  triangle.uvs = {{0, 0}, {1, 0}, {0, 1}};
  triangle.joints = {{0, 0, 0, 0}, {0, 1, 0, 0}, {1, 0, 0, 0}};
  triangle.weights = {{1, 0, 0, 0}, {0.5f, 0.5f, 0, 0}, {1, 0, 0, 0}};
  triangle.indices = {0, 1, 2};
  triangle.material = 0;
  model.meshes.push_back({"triangle", {triangle}});
  model.skins.push_back({"skin", {0, 1}, {glm::mat4(1.0f), glm::mat4(1.0f)}});
  model.instances.push_back({0, 0, -1, glm::mat4(1.0f)});
  model.materials.push_back({"paint", glm::vec4(1.0f), 0, 0.0f, 1.0f, false});
  model.images.push_back({"texture", 2, 2, std::vector<uint8_t>(16, 200)});
  Motion wave;
  wave.name = "wave";
  wave.frame_rate = 30.0f;
  wave.resize(3, 2);
  for (size_t f = 0; f < 3; ++f) {
    wave.root_translations[f] = {0.0f, 0.1f * float(f), 0.0f};
    wave.frame_rotations(f)[1] = glm::angleAxis(0.3f * float(f), glm::vec3(0, 0, 1));
  }
  model.animations.push_back(wave);
  return model;
}

std::vector<Seed> gltf_seeds(const fs::path& scratch) {
  std::vector<Seed> seeds;
  const Model model = tiny_model();
  for (const char* name : {"tiny.glb", "tiny.gltf"}) {
    if (auto saved = save_gltf((scratch / name).string(), model); !saved) throw std::runtime_error(saved.message());
    seeds.push_back({name, read_bytes(scratch / name)});
  }
  seeds.push_back({"nodes.gltf", text_bytes(R"({"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],)"
                                            R"("nodes":[{"name":"a","children":[1]},{"name":"b","translation":[0,1,0]}]})")});
  return seeds;
}

constexpr std::string_view kBvh = R"(HIERARCHY
ROOT Hips
{
  OFFSET 0.0 90.0 0.0
  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
  JOINT Spine
  {
    OFFSET 0.0 10.0 0.0
    CHANNELS 3 Zrotation Yrotation Xrotation
    JOINT Head
    {
      OFFSET 0.0 30.0 0.0
      CHANNELS 3 Xrotation Yrotation Zrotation
      End Site
      {
        OFFSET 0.0 10.0 0.0
      }
    }
  }
}
MOTION
Frames: 3
Frame Time: 0.0333333
0.0 90.0 0.0 0.0 0.0 0.0 0.0 0.0 0.0 0.0 0.0 0.0
1.0 90.5 0.0 5.0 -2.0 1.0 3.0 0.0 -1.0 10.0 0.0 0.0
2.0 91.0 0.5 10.0 -4.0 2.0 6.0 0.0 -2.0 20.0 5.0 0.0
)";

std::vector<Seed> content_files(const char* folder) {
  std::vector<Seed> seeds;
  for (const auto& entry : fs::directory_iterator(fs::path(DEIXIS_SOURCE_DIR) / "content" / folder))
    if (entry.path().extension() == ".json") seeds.push_back({entry.path().filename().string(), read_bytes(entry.path())});
  return seeds;
}

std::vector<Seed> scenario_seeds() {
  auto seeds = content_files("scenarios");
  Scenario small;
  small.name = "small";
  small.character.model = "trainer.glb";
  small.cameras.push_back({"default"});
  ScenarioObject ball;
  ball.name = "ball";
  ball.shape = ScenarioShape::kSphere;
  ball.anchor = glm::vec3(0.0f, 0.5f, 0.0f);
  small.objects.push_back(ball);
  seeds.push_back({"small.json", text_bytes(scenario_to_json(small))});
  return seeds;
}

std::vector<Seed> vest_seeds() {
  auto seeds = content_files("vests");
  seeds.push_back({"glove.json", text_bytes(R"({"name": "glove", "heading": "free", "heading_site": "chest",)"
                                            R"( "countdown_s": 1.5, "sites": [{"site": "chest", "channel": "c"},)"
                                            R"( {"site": "rightHand", "channel": "h", "device": "slimevr", "frame": "enu"}],)"
                                            R"( "glove": {"channel": "g", "device": "glove5dt"}})")});
  return seeds;
}

std::vector<Seed> orientation_csv_seeds() {
  // The first byte is the entry's options byte (bit 0: rate 120 Hz).
  return {{"t_s.csv", text_bytes(std::string(1, '\0') +
                                 "# capture\nt_s,site,x,y,z,w\n0.000,right_forearm,0,0,0,1\n0.000,right_hand,0,0.6,0,0.8\n"
                                 "0.008,right_forearm,0.01,0,0,0.99995\n0.008,right_hand,0,0.6,0,0.8\n")},
          {"rate.csv", text_bytes(std::string(1, '\1') + "site,qw,qx,qy,qz\nspine,1,0,0,0\nhead,0.8,0,0.6,0\nspine,1,0,0,0\n")},
          {"t_ns.csv", text_bytes(std::string(1, '\2') + "t_ns,device_time_ns,device,channel,type,v0,v1,v2,v3\n"
                                                         "1000,5,sim,spine,orientation,0,0,0,1\n"
                                                         "2000,6,sim,buttons,button,3,1,,\n"
                                                         "3000,7,sim,spine,orientation,0,0.6,0,0.8\n")}};
}

// SQLite files as written, and rewritten with 512-byte pages (same content, a tenth of the
// bytes: mutations reach the records rather than empty page space).
void add_sqlite_seeds(std::vector<Seed>& seeds, const fs::path& path, const std::string& name) {
  seeds.push_back({name, read_bytes(path)});
  sqlite3* db = nullptr;
  const bool ok = sqlite3_open(path.c_str(), &db) == SQLITE_OK &&
                  sqlite3_exec(db, "PRAGMA journal_mode=DELETE; PRAGMA page_size=512; VACUUM;", nullptr, nullptr, nullptr) == SQLITE_OK;
  sqlite3_close(db);
  if (!ok) throw std::runtime_error("cannot compact " + path.string());
  seeds.push_back({"compact_" + name, read_bytes(path)});
}

dx_channel_info seed_channel(uint32_t index, dx_channel_type type, const char* name) {
  dx_channel_info channel{};
  channel.struct_size = sizeof(channel);
  channel.index = index;
  channel.type = type;
  std::snprintf(channel.name, sizeof(channel.name), "%s", name);
  std::snprintf(channel.frame, sizeof(channel.frame), "%s", "y_up");
  channel.rate_hz = 100.0f;
  return channel;
}

std::vector<Seed> dxrec_seeds(const fs::path& scratch) {
  const fs::path path = scratch / "small.dxrec";
  fs::remove(path);
  auto writer = recording::Writer::create(path.string());
  if (!writer) throw std::runtime_error(writer.error().message);
  auto device = (*writer)->add_device("sim_device", "rate=100",
                                      {seed_channel(0, DX_CHANNEL_ORIENTATION, "spine"), seed_channel(1, DX_CHANNEL_BUTTON, "b")});
  if (!device) throw std::runtime_error(device.error().message);
  for (uint64_t frame = 0; frame < 3; ++frame) {
    dx_sample sample{};
    sample.struct_size = sizeof(sample);
    sample.timestamp_ns = 1000000000ull + frame * 10000000ull;
    sample.sequence = frame;
    sample.quality = 1.0f;
    sample.type = DX_CHANNEL_ORIENTATION;
    sample.data.orientation[3] = 1.0f;
    (void)(*writer)->append(*device, sample);
    sample.channel = 1;
    sample.type = DX_CHANNEL_BUTTON;
    sample.data.button.code = 7;
    sample.data.button.pressed = uint32_t(frame % 2);
    if (auto appended = (*writer)->append(*device, sample); !appended) throw std::runtime_error(appended.message());
  }
  if (auto closed = (*writer)->close(); !closed) throw std::runtime_error(closed.message());
  std::vector<Seed> seeds;
  add_sqlite_seeds(seeds, path, "small.dxrec");
  return seeds;
}

// One cluster with one example of a synthetic pointing gesture, and a journal entry.
std::vector<Seed> gesture_db_seeds(const fs::path& scratch) {
  const fs::path path = scratch / "small.db";
  for (const char* suffix : {"", "-wal", "-shm", "-journal"}) fs::remove(path.string() + suffix);
  {
    auto db = GestureDatabase::open(path.string(), DbOpenMode::kCreate);
    if (!db) throw std::runtime_error(db.error().message);
    const Skeleton skeleton = test::make_arm_skeleton(false);
    test::GestureSpec spec;
    spec.frames = 40;
    spec.frame_rate = 15.0f;
    const Motion motion = test::make_gesture_motion(skeleton, spec);
    ExampleInput input;
    input.cluster = "point";
    input.name = "ex1";
    input.skeleton_name = "synthetic";
    input.skeleton = &skeleton;
    input.motion = &motion;
    input.stroke_time_s = spec.stroke;
    if (auto added = db->add_example(input); !added) throw std::runtime_error(added.error().message);
    if (auto set = db->set_cluster_settings("point", R"({"threshold":0.5})"); !set) throw std::runtime_error(set.message());
  }
  std::vector<Seed> seeds;
  add_sqlite_seeds(seeds, path, "small.db");
  return seeds;
}

}  // namespace

std::vector<Seed> make_seeds(std::string_view target, const fs::path& scratch) {
  fs::create_directories(scratch);
  if (target == "gltf") return gltf_seeds(scratch);
  if (target == "bvh") return {{"three_joints.bvh", text_bytes(kBvh)}};
  if (target == "scenario") return scenario_seeds();
  if (target == "vest") return vest_seeds();
  if (target == "orientation_csv") return orientation_csv_seeds();
  if (target == "dxrec") return dxrec_seeds(scratch);
  if (target == "gesture_db") return gesture_db_seeds(scratch);
  return device_seeds(target, scratch);
}

}  // namespace dx::fuzz
