// The CSV formats: the export row layout, and the orientation import (timestamps or a rate,
// sites, frames, the export read back, and errors that name the line and the field).
#include "deixis/recording/csv.hpp"
#include "recording_fixture.hpp"

namespace {

using namespace dx::test;
using dx::recording::OrientationCsvOptions;
using dx::recording::parse_orientation_csv;

TEST(RecordingCsv, ExportRowsPadToTheWidestPayload) {
  EXPECT_EQ(dx::recording::export_csv_header(4), "t_ns,device_time_ns,device,channel,type,v0,v1,v2,v3\n");
  const std::vector<dx_sample> frame = rig_frame(3);
  EXPECT_EQ(dx::recording::export_csv_row("rig", "buttons", frame[3], 4), "1030000000,30000074,rig,buttons,button,7,1,,\n");
  dx_sample q = frame[0];
  q.data.orientation[0] = 0.5f;
  q.data.orientation[1] = -0.25f;
  q.data.orientation[2] = 0.125f;
  q.data.orientation[3] = 0.1f;
  EXPECT_EQ(dx::recording::export_csv_row("rig", "spine", q, 5), "1030000000,30000074,rig,spine,orientation,0.5,-0.25,0.125,0.1,\n");
}

TEST(RecordingCsv, OrientationsPerSiteWithSeconds) {
  const std::string text =
      "# capture of two sensors\n"
      "t_s,site,x,y,z,w\n"
      "0.00,spine,0,0,0,1\n"
      "0.00,head,0,0.6,0,0.8\n"
      "0.01,spine,0.6,0,0,0.8\n"
      "0.01,head,0,0,0,1\r\n"
      "\n"
      "0.02,spine,0,0,0.6,0.8\n";
  auto csv = parse_orientation_csv(text, "two.csv", {0, "miniahrs"});
  ASSERT_TRUE(csv) << csv.error().message;
  ASSERT_EQ(csv->channels.size(), 2u);
  EXPECT_STREQ(csv->channels[0].name, "spine");
  EXPECT_STREQ(csv->channels[1].name, "head");
  EXPECT_STREQ(csv->channels[1].frame, "miniahrs");
  EXPECT_EQ(csv->channels[0].type, DX_CHANNEL_ORIENTATION);
  EXPECT_FLOAT_EQ(csv->channels[0].rate_hz, 100.0f);  // 2 frame steps over 0.02 s
  ASSERT_EQ(csv->samples.size(), 5u);
  EXPECT_EQ(csv->samples[2].timestamp_ns, 10000000u);
  EXPECT_EQ(csv->samples[2].sequence, 1u);
  EXPECT_EQ(csv->samples[4].sequence, 2u);
  EXPECT_EQ(csv->samples[1].channel, 1u);
  EXPECT_FLOAT_EQ(csv->samples[1].data.orientation[1], 0.6f);
  EXPECT_FLOAT_EQ(csv->samples[1].data.orientation[3], 0.8f);
}

TEST(RecordingCsv, RateGivesTimeWithoutATimeColumn) {
  const std::string text = "site,w,x,y,z\nspine,1,0,0,0\nhead,1,0,0,0\nspine,1,0,0,0\nhead,1,0,0,0\nspine,0.8,0.6,0,0\n";
  auto none = parse_orientation_csv(text, "norate.csv", {});
  ASSERT_FALSE(none);
  EXPECT_EQ(none.error().message, "norate.csv:1: header: no t_ns or t_s column, and no rate given (rate=HZ)");
  auto csv = parse_orientation_csv(text, "rate.csv", {120, "y_up"});
  ASSERT_TRUE(csv) << csv.error().message;
  ASSERT_EQ(csv->samples.size(), 5u);
  EXPECT_EQ(csv->samples[2].sequence, 1u);  // spine again: the next frame
  EXPECT_EQ(csv->samples[4].timestamp_ns, 16666667u);
  EXPECT_FLOAT_EQ(csv->samples[4].data.orientation[0], 0.6f);  // columns by name, any order
  EXPECT_FLOAT_EQ(csv->channels[0].rate_hz, 120.0f);
}

TEST(RecordingCsv, ReadsItsOwnExportKeepingOrientationRows) {
  std::string text = dx::recording::export_csv_header(4);
  for (uint64_t f = 0; f < 3; ++f)
    for (const dx_sample& s : rig_frame(f)) {
      const char* names[] = {"spine", "head", "glove", "buttons", "accel"};
      text += dx::recording::export_csv_row("rig", names[s.channel], s, 4);
    }
  auto csv = parse_orientation_csv(text, "export.csv", {});
  ASSERT_TRUE(csv) << csv.error().message;
  ASSERT_EQ(csv->channels.size(), 2u);
  ASSERT_EQ(csv->samples.size(), 6u);
  const dx_sample original = rig_frame(2)[1];
  EXPECT_EQ(csv->samples[5].timestamp_ns, original.timestamp_ns);
  EXPECT_EQ(csv->samples[5].device_time_ns, original.device_time_ns);
  EXPECT_EQ(std::memcmp(csv->samples[5].data.orientation, original.data.orientation, 16), 0);  // exact floats
}

TEST(RecordingCsv, BadRowsNameTheLineAndField) {
  const std::string header = "t_ns,site,x,y,z,w\n0,spine,0,0,0,1\n";
  struct Case {
    std::string row;
    std::string error;
  } cases[] = {
      {"10,spine,0,abc,0,1\n", "bad.csv:3: field y: 'abc' is not a number"},
      {"10,spine,0,0,0,0.5\n", "bad.csv:3: fields x..w: not a unit quaternion (norm 0.5)"},
      {"10,spine,0,0,1\n", "bad.csv:3: 5 fields, the header has 6"},
      {"-5,spine,0,0,0,1\n", "bad.csv:3: field t_ns: '-5' is not an integer >= 0"},
      {",spine,0,0,0,1\n", "bad.csv:3: field t_ns: '' is not an integer >= 0"},
      {"10,,0,0,0,1\n", "bad.csv:3: field site: empty"},
      {"10,spine,0,0,0,1\n5,spine,0,0,0,1\n", "bad.csv:4: field t: 5 ns is before the previous row's 10 ns"},
      {"10,spine,nan,0,0,1\n", "bad.csv:3: field x: 'nan' is not a number"},
  };
  for (const Case& c : cases) {
    auto csv = parse_orientation_csv(header + c.row, "bad.csv", {});
    ASSERT_FALSE(csv) << c.row;
    EXPECT_EQ(csv.error().message, c.error);
  }
  // Seconds: negative, and too large for nanoseconds in 64 bits (noticed while fuzzing).
  for (const char* t : {"-1", "1e30", "2e10"}) {
    auto csv = parse_orientation_csv(std::string("t_s,site,x,y,z,w\n") + t + ",spine,0,0,0,1\n", "s.csv", {});
    ASSERT_FALSE(csv) << t;
    EXPECT_EQ(csv.error().message, std::string("s.csv:2: field t_s: '") + t + "' is not a time in seconds from 0 to 1e10");
  }
  auto no_site = parse_orientation_csv("t_ns,x,y,z,w\n", "h.csv", {});
  ASSERT_FALSE(no_site);
  EXPECT_EQ(no_site.error().message, "h.csv:1: header: no site (or channel) column");
  auto empty = parse_orientation_csv("# nothing\n", "e.csv", {});
  ASSERT_FALSE(empty);
  EXPECT_EQ(empty.error().message, "e.csv: empty (no header line)");
  auto rowless = parse_orientation_csv("t_ns,site,x,y,z,w\n", "r.csv", {});
  ASSERT_FALSE(rowless);
  EXPECT_EQ(rowless.error().message, "r.csv: no orientation rows");
}

}  // namespace
