// How much memory Embree 3's BVH takes for a mesh, built as
// ../shared/bench/embree_files_bench.cpp builds it (one triangle geometry with
// Embree-owned vertex and index buffers, MEDIUM quality unless told otherwise),
// measured with Embree's device memory monitor: every byte Embree allocates or
// frees internally is reported to the callback.
//
// Build:  g++ -O2 -std=c++17 bench/embree_memory.cpp -o /tmp/embree_memory -lembree3
// Run:    /tmp/embree_memory [--quality low|medium|high] [--threads T] MESH.obj
// Output: one JSON line: triangles, the geometry buffers' bytes, the bytes Embree
//         holds after rtcCommitScene beyond those buffers ("bvh_bytes"), and the
//         peak during the build.
//
// The OBJ reader takes 'v' and 'f' lines only, fan-triangulating polygons, like
// the bench (and luz's reader).
#include <embree3/rtcore.h>

#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

static std::atomic<int64_t> current{0};
static std::atomic<int64_t> peak{0};

static bool monitor(void*, ssize_t bytes, bool) {
  int64_t now = current.fetch_add(bytes) + bytes;
  int64_t p = peak.load();
  while (now > p && !peak.compare_exchange_weak(p, now)) {
  }
  return true;
}

int main(int argc, char** argv) {
  RTCBuildQuality quality = RTC_BUILD_QUALITY_MEDIUM;
  int threads = 0;
  const char* path = nullptr;
  for (int i = 1; i < argc; i++) {
    std::string a = argv[i];
    if (a == "--quality" && i + 1 < argc) {
      std::string q = argv[++i];
      quality = q == "low" ? RTC_BUILD_QUALITY_LOW : q == "high" ? RTC_BUILD_QUALITY_HIGH : RTC_BUILD_QUALITY_MEDIUM;
    } else if (a == "--threads" && i + 1 < argc) {
      threads = atoi(argv[++i]);
    } else {
      path = argv[i];
    }
  }
  if (!path) {
    fprintf(stderr, "usage: embree_memory [--quality low|medium|high] [--threads T] MESH.obj\n");
    return 2;
  }
  FILE* f = fopen(path, "rb");
  if (!f) {
    fprintf(stderr, "cannot open %s\n", path);
    return 1;
  }
  std::vector<float> v;
  std::vector<uint32_t> t;
  std::vector<long> poly;
  char line[4096];
  while (fgets(line, sizeof line, f)) {
    char* q = line;
    while (*q == ' ' || *q == '\t') q++;
    if (q[0] == 'v' && (q[1] == ' ' || q[1] == '\t')) {
      float x, y, z;
      if (sscanf(q + 2, "%f %f %f", &x, &y, &z) == 3) {
        v.push_back(x);
        v.push_back(y);
        v.push_back(z);
      }
    } else if (q[0] == 'f' && (q[1] == ' ' || q[1] == '\t')) {
      poly.clear();
      char* s = q + 2;
      long nv = long(v.size() / 3);
      for (;;) {
        while (*s == ' ' || *s == '\t') s++;
        if (!*s || *s == '\n' || *s == '\r') break;
        char* e;
        long idx = strtol(s, &e, 10);
        if (e == s) break;
        while (*e && *e != ' ' && *e != '\t' && *e != '\n' && *e != '\r') e++;
        s = e;
        poly.push_back(idx > 0 ? idx - 1 : nv + idx);
      }
      for (size_t k = 1; k + 1 < poly.size(); k++) {
        t.push_back(uint32_t(poly[0]));
        t.push_back(uint32_t(poly[k]));
        t.push_back(uint32_t(poly[k + 1]));
      }
    }
  }
  fclose(f);
  std::string cfg = threads > 0 ? "threads=" + std::to_string(threads) : "";
  RTCDevice dev = rtcNewDevice(cfg.c_str());
  rtcSetDeviceMemoryMonitorFunction(dev, monitor, nullptr);
  RTCScene scene = rtcNewScene(dev);
  rtcSetSceneBuildQuality(scene, quality);
  RTCGeometry g = rtcNewGeometry(dev, RTC_GEOMETRY_TYPE_TRIANGLE);
  rtcSetGeometryBuildQuality(g, quality);
  size_t nv = v.size() / 3, nt = t.size() / 3;
  float* vb = (float*)rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), nv);
  memcpy(vb, v.data(), v.size() * sizeof(float));
  uint32_t* ib = (uint32_t*)rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(uint32_t), nt);
  memcpy(ib, t.data(), t.size() * sizeof(uint32_t));
  rtcCommitGeometry(g);
  rtcAttachGeometry(scene, g);
  rtcReleaseGeometry(g);
  int64_t buffers = current.load();
  peak.store(buffers);
  rtcCommitScene(scene);
  int64_t after = current.load();
  printf("{\"mesh\":\"%s\",\"triangles\":%zu,\"vertices\":%zu,\"buffer_bytes\":%lld,\"bvh_bytes\":%lld,"
         "\"build_peak_bytes\":%lld}\n",
         path, nt, nv, (long long)buffers, (long long)(after - buffers), (long long)(peak.load() - buffers));
  rtcReleaseScene(scene);
  rtcReleaseDevice(dev);
  return 0;
}
