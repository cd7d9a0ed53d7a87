// Time scales against published values: the GPS epoch, GPS week numbers printed in SP3 headers,
// the IERS leap-second dates, and the BeiDou/Galileo/GLONASS definitions.
#include "gnssray/core/error.hpp"
#include "gnssray/time/time.hpp"

#include <gtest/gtest.h>

using namespace gnssray;

TEST(Time, GpsEpochIsZero) {
  const auto t = fromCalendar({1980, 1, 6, 0, 0, 0.0}, TimeScale::GPST);
  EXPECT_EQ(t.nanoseconds(), 0);
  // At the GPS epoch UTC was GPST (TAI - UTC = 19 s then).
  EXPECT_EQ(gpstMinusUtc(t), 0);
}

TEST(Time, WeekAndSecondsMatchSp3Header) {
  // WUM0MGXFIN_20191020000 starts at 2019-04-12 00:00:00 GPST, "## 2048 432000.00000000".
  const auto t = fromCalendar({2019, 4, 12, 0, 0, 0.0}, TimeScale::GPST);
  EXPECT_EQ(t.week(), 2048);
  EXPECT_DOUBLE_EQ(t.secondsOfWeek(), 432000.0);
  EXPECT_EQ(GpsTime::fromWeekSeconds(2048, 432000.0), t);
}

TEST(Time, LeapSecondTable) {
  EXPECT_EQ(gpstMinusUtc(parseIso8601("2016-12-31T23:59:59Z")), 17);
  EXPECT_EQ(gpstMinusUtc(parseIso8601("2017-01-01T00:00:00Z")), 18);
  EXPECT_EQ(gpstMinusUtc(parseIso8601("2009-04-01T00:00:00Z")), 15);
  EXPECT_EQ(gpstMinusUtc(parseIso8601("2012-06-30T23:59:59Z")), 15);
  EXPECT_EQ(gpstMinusUtc(parseIso8601("2012-07-01T00:00:00Z")), 16);
  EXPECT_EQ(taiMinusUtc(parseIso8601("2023-02-19T00:00:00Z")), 37);
}

TEST(Time, AcrossLeapSecond2016) {
  const auto before = parseIso8601("2016-12-31T23:59:59Z");
  const auto leap = parseIso8601("2016-12-31T23:59:60Z");
  const auto after = parseIso8601("2017-01-01T00:00:00Z");
  // The inserted second makes the UTC minute 61 s long.
  EXPECT_DOUBLE_EQ(leap - before, 1.0);
  EXPECT_DOUBLE_EQ(after - leap, 1.0);
  EXPECT_DOUBLE_EQ(after - before, 2.0);
  EXPECT_EQ(formatIso8601Utc(leap), "2016-12-31T23:59:60Z");
  EXPECT_EQ(formatIso8601Utc(leap + 0.5, 1), "2016-12-31T23:59:60.5Z");
  EXPECT_EQ(formatIso8601Utc(after), "2017-01-01T00:00:00Z");
  EXPECT_EQ(formatIso8601Utc(before), "2016-12-31T23:59:59Z");
  // GPST reads 2017-01-01T00:00:17 at the leap second (GPST - UTC was 17 s).
  EXPECT_EQ(formatGpst(leap), "2017-01-01T00:00:17 GPST");
  EXPECT_EQ(formatGpst(after), "2017-01-01T00:00:18 GPST");
}

TEST(Time, SecondSixtyOnlyDuringLeapSecond) {
  EXPECT_THROW(parseIso8601("2016-12-30T23:59:60Z"), ConfigurationError);
  EXPECT_THROW(parseIso8601("2018-12-31T23:59:60Z"), ConfigurationError);
  EXPECT_NO_THROW(parseIso8601("2015-06-30T23:59:60Z"));
}

TEST(Time, OtherScales) {
  const auto t = parseIso8601("2019-04-12T00:39:56Z");
  // BDT = GPST - 14 s; TAI = GPST + 19 s; GST = GPST; GLONASST = UTC + 3 h.
  const auto gpst = toCalendar(t, TimeScale::GPST);
  EXPECT_EQ(gpst.hour, 0);
  EXPECT_EQ(gpst.minute, 40);
  EXPECT_DOUBLE_EQ(gpst.second, 14.0);
  const auto bdt = toCalendar(t, TimeScale::BDT);
  EXPECT_EQ(bdt.minute, 40);
  EXPECT_DOUBLE_EQ(bdt.second, 0.0);
  const auto tai = toCalendar(t, TimeScale::TAI);
  EXPECT_EQ(tai.minute, 40);
  EXPECT_DOUBLE_EQ(tai.second, 33.0);
  const auto glo = toCalendar(t, TimeScale::GLONASST);
  EXPECT_EQ(glo.hour, 3);
  EXPECT_EQ(glo.minute, 39);
  EXPECT_DOUBLE_EQ(glo.second, 56.0);
  for (auto scale :
       {TimeScale::GPST, TimeScale::UTC, TimeScale::TAI, TimeScale::GLONASST, TimeScale::GST, TimeScale::BDT}) {
    EXPECT_EQ(fromCalendar(toCalendar(t, scale), scale), t) << timeScaleName(scale);
  }
  // GLONASST across midnight and across the leap second (02:59:60 Moscow).
  const auto leap = parseIso8601("2016-12-31T23:59:60Z");
  const auto gl = toCalendar(leap, TimeScale::GLONASST);
  EXPECT_EQ(gl.day, 1);
  EXPECT_EQ(gl.hour, 2);
  EXPECT_EQ(gl.minute, 59);
  EXPECT_DOUBLE_EQ(gl.second, 60.0);
  EXPECT_EQ(fromCalendar(gl, TimeScale::GLONASST), leap);
}

TEST(Time, IsoForms) {
  const auto z = parseIso8601("2021-04-28T19:00:00Z");
  EXPECT_EQ(parseIso8601("2021-04-28T21:00:00+02:00"), z);
  EXPECT_EQ(parseIso8601("2021-04-28T14:30:00-0430"), z);
  EXPECT_EQ(parseIso8601("2021-04-28 19:00"), z);
  EXPECT_EQ(parseIso8601("2021-04-28T19:00:00"), z); // bare means UTC
  EXPECT_DOUBLE_EQ(parseIso8601("2021-04-28T19:00:00.250Z") - z, 0.25);
  EXPECT_DOUBLE_EQ(parseIso8601("2021-04-28T19:00:00", TimeScale::GPST) - z, -18.0);
  EXPECT_EQ(parseIso8601("2021-04-29T01:00:00+06:00"), z); // offset crosses midnight
  EXPECT_EQ(formatIso8601Utc(z), "2021-04-28T19:00:00Z");
  EXPECT_EQ(formatIso8601Utc(z + 0.9996, 3), "2021-04-28T19:00:01.000Z");
  for (const char* bad : {"", "2021", "2021-13-01T00:00:00Z", "2021-02-30T00:00Z", "2021-04-28T25:00Z",
                          "2021-04-28T19:00:00Q", "2021-04-28T19:00:00+2", "28/04/2021", "2021-04-28T19:0a"}) {
    EXPECT_THROW(parseIso8601(bad), ConfigurationError) << bad;
  }
  // Years whose nanoseconds since 1980 overflow int64 (found by fuzz_time: 9023-02-19 was signed
  // overflow in the nanosecond count) are refused; the limits themselves are accepted.
  for (const char* bad : {"9023-02-19T12:00", "2262-01-01", "1699-12-31T23:59:59Z", "0000-01-01"}) {
    EXPECT_THROW(parseIso8601(bad), ConfigurationError) << bad;
  }
  EXPECT_EQ(formatIso8601Utc(parseIso8601("2261-12-31T23:59:59Z")), "2261-12-31T23:59:59Z");
  EXPECT_EQ(formatIso8601Utc(parseIso8601("1700-01-01T00:00:00Z")), "1700-01-01T00:00:00Z");
}

TEST(Time, Durations) {
  EXPECT_DOUBLE_EQ(parseDuration("30s"), 30.0);
  EXPECT_DOUBLE_EQ(parseDuration("10min"), 600.0);
  EXPECT_DOUBLE_EQ(parseDuration("2h"), 7200.0);
  EXPECT_DOUBLE_EQ(parseDuration("1.5h"), 5400.0);
  EXPECT_DOUBLE_EQ(parseDuration("1h30min"), 5400.0);
  EXPECT_DOUBLE_EQ(parseDuration("90"), 90.0);
  EXPECT_DOUBLE_EQ(parseDuration("500ms"), 0.5);
  EXPECT_DOUBLE_EQ(parseDuration("1d"), 86400.0);
  for (const char* bad : {"", "abc", "10 parsecs", "1.2.3s", "h"}) {
    EXPECT_THROW(parseDuration(bad), ConfigurationError) << bad;
  } // 10^308 days is a finite number but not a finite number of seconds: refused, not infinity.
  EXPECT_THROW(parseDuration("1" + std::string(308, '0') + "d"), ConfigurationError);
}
