// The long survey's load control (perf/survey.h): the control map really stays as small as the
// survey's first frames, and the ratio divides the control out.
#include <gtest/gtest.h>

#include <cmath>

#include "sonarmap/perf/survey.h"

using namespace sonarmap::perf;

TEST(Survey, ControlMapHoldsOnlyTheFirstFrames) {
  SurveyOptions o;
  o.frames = 6;
  o.pooling = 4;  // the same geometry, a quarter of the pixels: quick under the sanitizers
  o.control_every = 1;
  o.control_map_frames = 2;
  const std::vector<SurveyFrame> frames = runSurvey(o);
  ASSERT_EQ(frames.size(), 6u);
  // The survey's map grows; the control is cleared every 2 frames and replays the survey's poses
  // 1 and 2 from an empty map, so its size after each of its frames equals the survey's after
  // frame 1 or 2, exactly (the same frames integrated in the same order).
  EXPECT_GT(frames[5].blocks, frames[1].blocks);
  for (const SurveyFrame& f : frames) {
    ASSERT_TRUE(f.has_control) << f.frame;
    EXPECT_EQ(f.control_blocks, frames[(f.frame - 1) % 2].blocks) << f.frame;
    EXPECT_GT(f.control_cpu_s, 0.0);
  }
}

TEST(Survey, ControlEveryNthFrameOnly) {
  SurveyOptions o;
  o.frames = 7;
  o.pooling = 4;
  o.control_every = 3;
  const std::vector<SurveyFrame> frames = runSurvey(o);
  for (const SurveyFrame& f : frames) EXPECT_EQ(f.has_control, (f.frame - 1) % 3 == 0) << f.frame;
  o.control_every = 0;
  for (const SurveyFrame& f : runSurvey(o)) EXPECT_FALSE(f.has_control);
  o.control_every = -1;
  EXPECT_THROW(runSurvey(o), std::invalid_argument);
}

TEST(Survey, RatioIsMedianOverMedianInTheWindow) {
  std::vector<SurveyFrame> frames(6);
  const double survey_ms[] = {1, 4, 6, 5, 100, 100}, control_ms[] = {9, 2, 0, 3, 0, 9};
  for (int i = 0; i < 6; ++i) {
    frames[i].frame = i + 1;
    frames[i].cpu_s = survey_ms[i] * 1e-3;
    frames[i].has_control = i == 1 || i == 3 || i == 0 || i == 5;
    frames[i].control_cpu_s = control_ms[i] * 1e-3;
  }
  // Frames 2-4: survey median of {4, 6, 5} = 5; controls on frames 2 and 4: median of {2, 3} = 2.5.
  EXPECT_DOUBLE_EQ(surveyToControlRatio(frames, 2, 4), 2.0);
  // Frame 3 alone has no control.
  EXPECT_TRUE(std::isnan(surveyToControlRatio(frames, 3, 3)));
}
