function text = export_route(route, format, varargin)
%OCEAN_NAV.EXPORT_ROUTE A plan or a track as GeoJSON, CSV or a Slocum glider goto list.
%   text = ocean_nav.export_route(waypoints, 'geojson')          % waypoints from ocean_nav.plan
%   ocean_nav.export_route(waypoints, 'slocum', 'path', 'goto_l10.ma', 'min_spacing_m', 2000)
%   text = ocean_nav.export_route(track, 'csv', 'field', field)  % a track from ocean_nav.rollout
%   FORMAT is 'geojson', 'csv' or 'slocum' (OceanNavExportFormat). Name-value options: 'path'
%   (write that file instead of returning the text), 'field' (the field a rollout track was
%   flown in: it places the track in lon/lat and time), 'when_wpt_dist_m' and 'min_spacing_m'
%   (Slocum goto lists). GeoJSON and Slocum need a geographic field. Headings are written in
%   (-pi, pi].
ocean_nav.init();
code = find(strcmpi(format, {'geojson', 'csv', 'slocum'})) - 1;
if isempty(code)
    error('ocean_nav:INVALID_ARGUMENT', 'format is ''geojson'', ''csv'' or ''slocum''');
end
options = ocean_nav_mex('export_options_default');
options.format = code;
path = '';
field = [];
for k = 1:2:numel(varargin)
    switch lower(varargin{k})
        case 'path'
            path = char(varargin{k + 1});
        case 'field'
            field = varargin{k + 1};
        otherwise
            options = ocean_nav.set_fields(options, varargin{k}, varargin{k + 1});
    end
end
if isempty(field)
    if isempty(path)
        text = ocean_nav_mex('export_waypoints', route, options);
    else
        ocean_nav_mex('export_waypoints_file', route, options, path);
        text = '';
    end
elseif isempty(path)
    text = ocean_nav_mex('export_trajectory', field.Handle, route, options);
else
    ocean_nav_mex('export_trajectory_file', field.Handle, route, options, path);
    text = '';
end
end
