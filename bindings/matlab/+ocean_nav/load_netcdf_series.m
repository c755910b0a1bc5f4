function field = load_netcdf_series(paths, varargin)
%OCEAN_NAV.LOAD_NETCDF_SERIES Loads several NetCDF files forming one time series (the same
%grid, times ascending from file to file) into one field (ocean_nav_field_load_netcdf_series).
%PATHS is a cell array of file names in time order, or one name whose file part holds *, ? or
%[set] (the matching files, sorted by name); name-value pairs override ocean_nav.netcdf_options.
%Errors name the file that does not fit ('ocean_nav:GRID_MISMATCH', 'ocean_nav:MISSING_VARIABLE').
%   field = ocean_nav.load_netcdf_series({'day1.nc', 'day2.nc'}, 'cell_size_m', 2000);
%   field = ocean_nav.load_netcdf_series('days/wcofs_*.nc');
if iscell(paths) || isstring(paths)
    list = strjoin(cellstr(paths), char(10));
else
    list = char(paths);
end
options = ocean_nav.netcdf_options(varargin{:});
field = ocean_nav.Field(ocean_nav_mex('field_load_netcdf_series', list, options), options);
end
