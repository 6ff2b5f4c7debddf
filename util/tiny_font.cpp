#include "util/tiny_font.h"

#include <algorithm>
#include <cctype>

namespace skelgi {
namespace {

// One string of 7 rows of 5 per character ('#': ink). Lower-case letters are 5 rows high; those with a
// descender (g, j, p, q, y) keep it inside the same 5 rows, so that every glyph fits the 7.
struct Glyph {
    char c;
    const char* rows;
};
constexpr Glyph kGlyphs[] = {
    {'0', ".###.#...##..###.#.###..##...#.###."},
    {'1', "..#...##....#....#....#....#...###."},
    {'2', ".###.#...#....#...#...#...#...#####"},
    {'3', "####.....#....#.###.....#....#####."},
    {'4', "...#...##..#.#.#..#.#####...#....#."},
    {'5', "######....####.....#....##...#.###."},
    {'6', "..##..#...#....####.#...##...#.###."},
    {'7', "#####....#...#...#...#....#....#..."},
    {'8', ".###.#...##...#.###.#...##...#.###."},
    {'9', ".###.#...##...#.####....#...#..##.."},
    {'.', "..........................##...##.."},
    {',', "...........................#...#..."},
    {'-', "................###................"},
    {'+', ".......#....#..#####..#....#......."},
    {'/', "....#....#...#...#...#...#....#...."},
    {':', ".......#....#.........#....#......."},
    {'(', "...#...#...#....#....#.....#.....#."},
    {')', ".#.....#.....#....#....#...#...#..."},
    {'W', "#...##...##...##.#.##.#.###.###...#"},
    {'a', "...........###.....#.#####...#.####"},
    {'b', "#....#....####.#...##...##...#####."},
    {'c', "...........#####....#....#.....####"},
    {'d', "....#....#.#####...##...##...#.####"},
    {'e', "...........###.#...#######.....###."},
    {'f', "..##..#...####..#....#....#....#..."},
    {'g', "...........#####...#.####....#.###."},
    {'h', "#....#....####.#...##...##...##...#"},
    {'i', "..#........##....#....#....#...###."},
    {'j', "...#........##....#....#.#..#..##.."},
    {'k', "#....#....#..#.#.#..##...#.#..#..#."},
    {'l', ".##....#....#....#....#....#...###."},
    {'m', "..........##.#.#.#.##.#.##...##...#"},
    {'n', "..........####.#...##...##...##...#"},
    {'o', "...........###.#...##...##...#.###."},
    {'p', "..........####.#...#####.#....#...."},
    {'q', "...........#####...#.####....#....#"},
    {'r', "..........#.##.##..##....#....#...."},
    {'s', "...........#####.....###.....#####."},
    {'t', ".#....#...####..#....#....#..#..##."},
    {'u', "..........#...##...##...##..##.##.#"},
    {'v', "..........#...##...##...#.#.#...#.."},
    {'w', "..........#...##...##.#.##.#.#.#.#."},
    {'x', "..........#...#.#.#...#...#.#.#...#"},
    {'y', "..........#...##...#.####....#.###."},
    {'z', "..........#####...#...#...#...#####"},
};

const char* glyph_rows(char c) {
    for (const Glyph& g : kGlyphs)
        if (g.c == c) return g.rows;
    const char lower = char(std::tolower(static_cast<unsigned char>(c)));
    if (lower != c)
        for (const Glyph& g : kGlyphs)
            if (g.c == lower) return g.rows;
    return nullptr;
}

}  // namespace

int tiny_text_width(std::string_view s, int scale) {
    int w = 0;
    for (char c : s)
        if (c != '^') w += 6 * scale;
    return w > 0 ? w - scale : 0;
}

void draw_tiny_text(std::vector<std::uint8_t>& rgba8, std::uint32_t width, std::uint32_t height, int x, int y_top,
                    std::string_view s, int scale, std::array<std::uint8_t, 3> colour) {
    bool raised = false;
    for (char c : s) {
        if (c == '^') {
            raised = true;
            continue;
        }
        const char* rows = glyph_rows(c);
        // A superscript is drawn at 3/5 size from the top of the line.
        const int sc = raised ? std::max(1, scale * 3 / 5) : scale;
        if (rows)
            for (int gy = 0; gy < 7; ++gy)
                for (int gx = 0; gx < 5; ++gx) {
                    if (rows[gy * 5 + gx] != '#') continue;
                    for (int sy = 0; sy < sc; ++sy)
                        for (int sx = 0; sx < sc; ++sx) {
                            const int px = x + gx * sc + sx, py = y_top + gy * sc + sy;
                            if (px < 0 || py < 0 || px >= int(width) || py >= int(height)) continue;
                            const std::size_t i = (std::size_t(py) * width + std::size_t(px)) * 4;
                            if (i + 3 >= rgba8.size()) continue;
                            rgba8[i] = colour[0];
                            rgba8[i + 1] = colour[1];
                            rgba8[i + 2] = colour[2];
                            rgba8[i + 3] = 255;
                        }
                }
        x += 6 * scale;
        raised = false;
    }
}

}  // namespace skelgi
