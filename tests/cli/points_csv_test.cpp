#include <gtest/gtest.h>

#include "engine/scene/query_points.h"

using skelgi::parse_points_csv;

TEST(PointsCsv, ParsesNamesCommentsAndNormalises) {
    const auto r = parse_points_csv("# header\n1,2,3,0,0,2,A\n\n 4 , 5 , 6 , 3 , 0 , 4\n", "t.csv");
    ASSERT_TRUE(r.ok()) << r.error().message;
    ASSERT_EQ(r->size(), 2u);
    EXPECT_EQ((*r)[0].name, "A");
    EXPECT_DOUBLE_EQ((*r)[0].n.z, 1.0);
    EXPECT_EQ((*r)[1].name, "4");  // unnamed: its line number
    EXPECT_DOUBLE_EQ((*r)[1].p.y, 5.0);
    EXPECT_DOUBLE_EQ((*r)[1].n.x, 0.6);
}

TEST(PointsCsv, RejectsBadLinesWithLineNumbers) {
    struct Case { const char* text; const char* needle; };
    const Case cases[] = {
        {"1,2,3,0,1\n", "t.csv:1: expected"},
        {"1,2,3,0,1,0\n1,2,x,0,1,0\n", "t.csv:2: field 3 is not a number"},
        {"nan,2,3,0,1,0\n", "not finite"},
        {"1,2,3,inf,1,0\n", "not finite"},
        {"1,2,3,0,0,0\n", "zero length"},
        {"# only a comment\n", "no points"},
        {"1,2,3,0,1,0,a,b\n", "expected"},
    };
    for (const Case& c : cases) {
        const auto r = parse_points_csv(c.text, "t.csv");
        ASSERT_FALSE(r.ok()) << c.text;
        EXPECT_NE(r.error().message.find(c.needle), std::string::npos) << r.error().message;
    }
}
