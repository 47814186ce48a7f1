-- wrk script: every request a different view (azimuth), so that no two
-- requests share an image and the server's image cache never hits.
--   wrk -t2 -c16 -d20s --latency -s bench/http/render_distinct_views.lua \
--       "http://127.0.0.1:8080/api/v1/volumes/engine/render?width=256&height=256&samples=auto"
-- Each wrk thread takes its own fraction of a degree, so threads never repeat
-- each other's views either.

local threads = 0

function setup(thread)
  thread:set("id", threads)
  threads = threads + 1
end

function init(args)
  n = 0
end

function request()
  n = n + 1
  local azimuth = n + id / 100
  return wrk.format("GET", wrk.path .. "&azimuth=" .. string.format("%.2f", azimuth))
end
