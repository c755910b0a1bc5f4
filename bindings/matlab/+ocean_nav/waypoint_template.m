function w = waypoint_template()
%OCEAN_NAV.WAYPOINT_TEMPLATE A zero OceanNavWaypoint (the fields of a plan's waypoints).
w = struct('t_s', 0, 'unix_time_s', 0, 'x_m', 0, 'y_m', 0, 'heading_rad', 0, 'turn_rate_radps', 0, ...
    'lat_deg', 0, 'lon_deg', 0, 'medium', int32(0), 'reserved', int32(0));
end
