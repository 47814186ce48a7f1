#include "core/volume/density_mapping.h"

#include <algorithm>
#include <cmath>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/util/error.h"
#include "core/util/nested_json.h"
#include "core/util/parallel.h"
#include "core/util/parse.h"

namespace mcvr {

using nlohmann::json;

namespace {

constexpr size_t kMaxTransferFileBytes = size_t(1) << 20;
constexpr size_t kMaxLabelBytes = 256;

constexpr WindowPreset kPresets[] = {
    {"bone", 1800.0, 400.0},
    {"soft-tissue", 400.0, 40.0},
    {"lung", 1500.0, -600.0},
};

double tableDensity(const std::vector<TransferPoint>& p, double x) {
    if (x <= p.front().value) return p.front().density;
    if (x >= p.back().value) return p.back().density;
    const auto above = std::upper_bound(
        p.begin(), p.end(), x, [](double v, const TransferPoint& q) { return v < q.value; });
    const TransferPoint& b = *above;
    const TransferPoint& a = *(above - 1);
    return a.density + (x - a.value) * ((b.density - a.density) / (b.value - a.value));
}

// One loop per transfer, so that the choice is made once a span, not once
// a sample.
template <typename Transfer>
void mapSpan(std::span<float> samples, const Rescale& r, Transfer transfer) {
    parallelFor(0, int64_t(samples.size()), int64_t(1) << 18, [&](int, int64_t b, int64_t e) {
        for (int64_t i = b; i < e; ++i)
            samples[size_t(i)] = float(transfer(r.apply(double(samples[size_t(i)]))));
    });
}

std::string tableProblem(const std::vector<TransferPoint>& points) {
    if (points.size() < 2 || points.size() > kMaxTransferPoints)
        return "a table has 2 to " + std::to_string(kMaxTransferPoints) + " points, not " +
               std::to_string(points.size());
    bool positive = false;
    for (size_t i = 0; i < points.size(); ++i) {
        const TransferPoint& p = points[i];
        if (!std::isfinite(p.value) || !std::isfinite(p.density) || p.density < 0.0)
            return "point " + std::to_string(i) + " (" + formatNumber(p.value) + ", " +
                   formatNumber(p.density) + "): values and densities are finite, densities >= 0";
        if (i > 0 && !(p.value > points[i - 1].value))
            return "point " + std::to_string(i) + " has the value " + formatNumber(p.value) +
                   ", not above the value before it (" + formatNumber(points[i - 1].value) +
                   "): values increase strictly";
        positive = positive || p.density > 0.0;
    }
    if (!positive) return "every density of the table is 0: it maps every value to nothing";
    return "";
}

[[noreturn]] void badField(const std::string& where, const std::string& field,
                           const std::string& expected) {
    throw ArgumentError(where + ": \"" + field + "\": expected " + expected);
}

double finiteNumber(const json& v, const std::string& where, const std::string& field) {
    if (!v.is_number() || !std::isfinite(v.get<double>()))
        badField(where, field, "a finite number");
    return v.get<double>();
}

std::pair<double, double> numberPair(const json& v, const std::string& where,
                                     const std::string& field) {
    if (!v.is_array() || v.size() != 2) badField(where, field, "an array of two numbers");
    return {finiteNumber(v[0], where, field), finiteNumber(v[1], where, field)};
}

std::vector<TransferPoint> readPoints(const json& v, const std::string& where,
                                      const std::string& field) {
    if (!v.is_array() || v.size() > kMaxTransferPoints)
        badField(where, field,
                 "an array of at most " + std::to_string(kMaxTransferPoints) +
                     " [VALUE, DENSITY] pairs");
    std::vector<TransferPoint> points;
    for (const json& p : v) {
        const auto [value, density] = numberPair(p, where, field);
        points.push_back({value, density});
    }
    return points;
}

void readHounsfield(const json& v, const std::string& where, DensityMapping& m) {
    if (!v.is_object() || v.size() != 2 || !v.contains("water") || !v.contains("floor"))
        badField(where, "hu", "{\"water\": MU_WATER, \"floor\": HU}");
    m.transfer = DensityTransfer::Hounsfield;
    m.muWater = finiteNumber(v["water"], where, "hu.water");
    m.huFloor = finiteNumber(v["floor"], where, "hu.floor");
}

void readLabel(const json& v, const std::string& where, DensityMapping& m) {
    if (!v.is_string() || v.get_ref<const std::string&>().size() > kMaxLabelBytes)
        badField(where, "label",
                 "a string of at most " + std::to_string(kMaxLabelBytes) + " bytes");
    m.label = v.get<std::string>();
}

}  // namespace

double DensityMapping::map(double value) const {
    const double x = rescale.apply(value);
    switch (transfer) {
        case DensityTransfer::None:
            return x;
        case DensityTransfer::Hounsfield:
            return x > huFloor ? muWater * std::max(0.0, 1.0 + x / 1000.0) : 0.0;
        case DensityTransfer::Window:
            return x <= low ? 0.0 : x >= high ? 1.0 : (x - low) / (high - low);
        case DensityTransfer::Table:
            return tableDensity(points, x);
    }
    return x;
}

void DensityMapping::apply(std::span<float> samples) const {
    switch (transfer) {
        case DensityTransfer::None:
            return mapSpan(samples, rescale, [](double x) { return x; });
        case DensityTransfer::Hounsfield:
            return mapSpan(samples, rescale, [this](double x) {
                return x > huFloor ? muWater * std::max(0.0, 1.0 + x / 1000.0) : 0.0;
            });
        case DensityTransfer::Window:
            return mapSpan(samples, rescale, [this](double x) {
                return x <= low ? 0.0 : x >= high ? 1.0 : (x - low) / (high - low);
            });
        case DensityTransfer::Table:
            return mapSpan(samples, rescale, [this](double x) { return tableDensity(points, x); });
    }
}

std::string DensityMapping::describe() const {
    std::string text;
    if (!rescale.isIdentity())
        text = "rescale slope " + formatNumber(rescale.slope) + ", intercept " +
               formatNumber(rescale.intercept) + "; ";
    switch (transfer) {
        case DensityTransfer::None:
            text += "values as densities";
            break;
        case DensityTransfer::Hounsfield:
            text += "hu: mu = " + formatNumber(muWater) + "/mm (1 + HU/1000), 0 at and below " +
                    formatNumber(huFloor) + " HU";
            break;
        case DensityTransfer::Window:
            text += "window " + formatNumber(low) + " .. " + formatNumber(high);
            break;
        case DensityTransfer::Table:
            text += "transfer function of " + std::to_string(points.size()) + " points";
            break;
    }
    return label.empty() ? text : text + " (" + label + ")";
}

std::string DensityMapping::problem() const {
    if (!std::isfinite(rescale.slope) || rescale.slope == 0.0 || !std::isfinite(rescale.intercept))
        return "rescale slope " + formatNumber(rescale.slope) + ", intercept " +
               formatNumber(rescale.intercept) + ": both finite, the slope not 0";
    switch (transfer) {
        case DensityTransfer::None:
            return "";
        case DensityTransfer::Hounsfield:
            if (!(muWater > 0.0) || !std::isfinite(muWater) || !std::isfinite(huFloor))
                return "hu: mu_water " + formatNumber(muWater) + ", floor " +
                       formatNumber(huFloor) + ": mu_water finite and above 0, the floor finite";
            return "";
        case DensityTransfer::Window:
            if (!std::isfinite(low) || !std::isfinite(high) || !(low < high))
                return "window " + formatNumber(low) + " .. " + formatNumber(high) +
                       ": LOW and HIGH finite, LOW below HIGH";
            return "";
        case DensityTransfer::Table:
            return tableProblem(points);
    }
    return "";
}

void toJson(json& j, const DensityMapping& m, bool withLabel) {
    j = json::object();
    if (!m.rescale.isIdentity()) j["rescale"] = {m.rescale.slope, m.rescale.intercept};
    switch (m.transfer) {
        case DensityTransfer::None:
            break;
        case DensityTransfer::Hounsfield:
            j["hu"] = {{"water", m.muWater}, {"floor", m.huFloor}};
            break;
        case DensityTransfer::Window:
            j["window"] = {m.low, m.high};
            break;
        case DensityTransfer::Table: {
            json table = json::array();
            for (const TransferPoint& p : m.points) table.push_back({p.value, p.density});
            j["table"] = std::move(table);
            break;
        }
    }
    if (withLabel && !m.label.empty()) j["label"] = m.label;
}

DensityMapping densityFromJson(const json& j, const std::string& where) {
    if (!j.is_object()) throw ArgumentError(where + ": expected a JSON object");
    DensityMapping m;
    int transfers = 0;
    for (const auto& [key, value] : j.items()) {
        if (key == "rescale") {
            const auto [slope, intercept] = numberPair(value, where, key);
            m.rescale = {slope, intercept};
        } else if (key == "hu") {
            readHounsfield(value, where, m);
            ++transfers;
        } else if (key == "window") {
            std::tie(m.low, m.high) = numberPair(value, where, key);
            m.transfer = DensityTransfer::Window;
            ++transfers;
        } else if (key == "table") {
            m.points = readPoints(value, where, key);
            m.transfer = DensityTransfer::Table;
            ++transfers;
        } else if (key == "label") {
            readLabel(value, where, m);
        } else {
            throw ArgumentError(where + ": unknown field \"" + key +
                                "\"; expected rescale, hu, window, table, label");
        }
    }
    if (transfers > 1)
        throw ArgumentError(where + ": give one of \"hu\", \"window\" and \"table\", not " +
                            std::to_string(transfers));
    if (const std::string why = m.problem(); !why.empty()) throw ArgumentError(where + ": " + why);
    return m;
}

std::string identityText(const DensityMapping& m) {
    json j;
    toJson(j, m, false);
    return j.dump();
}

Rescale parseRescale(std::string_view text, std::string_view option) {
    const size_t comma = text.find(',');
    if (comma == std::string_view::npos)
        throw ArgumentError(std::string(option) + ": '" + std::string(text) +
                            "' is not SLOPE,INTERCEPT (value = SLOPE * stored + INTERCEPT)");
    const Rescale r{parseNumber(text.substr(0, comma), option),
                    parseNumber(text.substr(comma + 1), option)};
    if (!std::isfinite(r.slope) || r.slope == 0.0 || !std::isfinite(r.intercept))
        throw ArgumentError(std::string(option) + ": '" + std::string(text) +
                            "': the slope and intercept are finite and the slope is not 0");
    return r;
}

std::span<const WindowPreset> windowPresets() {
    return kPresets;
}

DensityMapping parseWindow(std::string_view text, std::string_view option) {
    DensityMapping m;
    m.transfer = DensityTransfer::Window;
    for (const WindowPreset& p : kPresets)
        if (text == p.name) {
            m.low = p.low();
            m.high = p.high();
            m.label = p.name;
            return m;
        }
    const size_t comma = text.find(',');
    std::string names;
    for (const WindowPreset& p : kPresets) names += std::string(names.empty() ? "" : ", ") + p.name;
    if (comma == std::string_view::npos)
        throw ArgumentError(std::string(option) + ": '" + std::string(text) +
                            "' is neither LOW,HIGH nor a preset (" + names + ")");
    m.low = parseNumber(text.substr(0, comma), option);
    m.high = parseNumber(text.substr(comma + 1), option);
    if (const std::string why = m.problem(); !why.empty())
        throw ArgumentError(std::string(option) + ": " + why);
    return m;
}

DensityTransfer parseDensityName(std::string_view text, std::string_view option) {
    if (text == "hu") return DensityTransfer::Hounsfield;
    if (text == "values") return DensityTransfer::None;
    throw ArgumentError(std::string(option) + ": '" + std::string(text) +
                        "': expected hu (Hounsfield units to linear attenuation) or values (the "
                        "values are the densities)");
}

DensityMapping parseTransferFunction(std::string_view text, const std::string& where) {
    json j;
    try {
        // Points nest two levels deep: anything deeper is no transfer function.
        j = parseNestedJson(text, 8);
    } catch (const JsonTooDeep&) {
        throw ArgumentError(where + ": not a transfer function: its JSON nests too deeply");
    } catch (const json::exception& e) {
        throw ArgumentError(where + ": not a JSON transfer function: " + e.what());
    }
    const std::string form = "{\"points\": [[VALUE, DENSITY], ...]}";
    if (!j.is_object() || !j.contains("points"))
        throw ArgumentError(where + ": expected a JSON object " + form);
    for (const auto& [key, value] : j.items())
        if (key != "points" && key != "description")
            throw ArgumentError(where + ": unknown field \"" + key +
                                "\"; a transfer function has \"points\" and may have a "
                                "\"description\"");
    DensityMapping m;
    m.transfer = DensityTransfer::Table;
    m.points = readPoints(j["points"], where, "points");
    if (const std::string why = tableProblem(m.points); !why.empty())
        throw ArgumentError(where + ": " + why);
    return m;
}

DensityMapping readTransferFunction(const std::string& path, const std::string& shownAs) {
    const std::string where = shownAs.empty() ? path : shownAs;
    std::ifstream in(path, std::ios::binary);
    if (!in) throw ArgumentError(where + ": cannot open the transfer function file");
    std::string text(kMaxTransferFileBytes + 1, '\0');
    in.read(text.data(), std::streamsize(text.size()));
    text.resize(size_t(in.gcount()));
    if (text.size() > kMaxTransferFileBytes)
        throw ArgumentError(where + ": a transfer function file holds at most 1 MiB");
    DensityMapping m = parseTransferFunction(text, where);
    const size_t slash = path.find_last_of('/');
    m.label = slash == std::string::npos ? path : path.substr(slash + 1);
    return m;
}

}  // namespace mcvr
