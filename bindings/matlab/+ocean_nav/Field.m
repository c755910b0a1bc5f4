classdef Field < handle
    %OCEAN_NAV.FIELD A current field (an OceanNavField handle), released when the object is
    %deleted or cleared. Immutable once made.
    %   field = ocean_nav.Field.analytic('vortex', 'peak_speed_mps', 0.6, ...
    %                                    'obstacles', ocean_nav.obstacle('circle', 3800, 1200, 250));
    %   field = ocean_nav.Field.load_netcdf('WCOFS_subset.nc', 'cell_size_m', 2000);
    %   s = field.sample(x, y, t);   % s.medium, s.u_mps, s.v_mps, s.jacobian_per_s (arrays)
    %   field = ocean_nav.Field.from_arrays(lon, lat, times_unix_s, u, v);  % u(i, j, k): nx x ny x nt
    %   info = field.info();  [x, y] = field.lonlat_to_xy(lon, lat);
    %   Forecasts of a field: ocean_nav.forecast; time series of files: ocean_nav.load_netcdf_series.

    properties (SetAccess = private)
        Handle      % the gateway's uint64 handle of the OceanNavField
        Options     % the options it was made from
    end

    methods (Static)
        function field = load_netcdf(path, varargin)
            %LOAD_NETCDF Loads the ocean current of a NetCDF file (ROMS/CROCO C-grid output or
            %a regular CF lat/lon product) onto a local east-north plane; name-value pairs
            %override ocean_nav.netcdf_options (box, time window, level, resolution, names).
            options = ocean_nav.netcdf_options(varargin{:});
            field = ocean_nav.Field(ocean_nav_mex('field_load_netcdf', char(path), options), options);
        end

        function field = from_arrays(x, y, times_unix_s, u_mps, v_mps, varargin)
            %FROM_ARRAYS A field from gridded currents in MATLAB arrays
            %(ocean_nav_field_new_from_arrays). X (nx) and Y (ny) are longitudes and latitudes
            %(degrees; the default grid) or x/y metres ('grid', 1); TIMES_UNIX_S (nt) the times of
            %the steps; U_MPS and V_MPS eastward/northward current of size nx x ny x nt, u(i, j, k)
            %at x(i), y(j), times_unix_s(k) (the order ncread returns a CF uo(time, lat, lon)
            %in). Name-value pairs: 'water_mask' (nx x ny, 0 or false for land) and the fields of
            %ocean_nav.array_field_options. The field's t = 0 is the first time.
            mask = [];
            keep = true(size(varargin));
            for k = 1:2:numel(varargin)
                if strcmpi(varargin{k}, 'water_mask')
                    mask = varargin{k + 1};
                    keep(k:k + 1) = false;
                end
            end
            nx = numel(x);
            ny = numel(y);
            nt = numel(times_unix_s);
            if ~isequal([size(u_mps, 1), size(u_mps, 2), size(u_mps, 3)], [nx ny nt]) || ~isequal(size(u_mps), size(v_mps))
                error('ocean_nav:GRID_MISMATCH', 'u_mps and v_mps must be numel(x) x numel(y) x numel(times_unix_s) = %d x %d x %d', nx, ny, nt);
            end
            if ~isempty(mask) && ~isequal(size(mask), [nx ny])
                error('ocean_nav:GRID_MISMATCH', 'water_mask must be numel(x) x numel(y) = %d x %d', nx, ny);
            end
            options = ocean_nav.array_field_options(varargin{keep});
            field = ocean_nav.Field(ocean_nav_mex('field_new_from_arrays', options, x, y, times_unix_s, u_mps, v_mps, mask), options);
        end

        function field = analytic(kind, varargin)
            %ANALYTIC An analytic field: pattern KIND with name-value overrides of its default
            %options, plus 'obstacles' (a struct array from ocean_nav.obstacle).
            obstacles = [];
            keep = true(size(varargin));
            for k = 1:2:numel(varargin)
                if strcmpi(varargin{k}, 'obstacles')
                    obstacles = varargin{k + 1};
                    keep(k:k + 1) = false;
                end
            end
            options = ocean_nav.analytic_options(kind, varargin{keep});
            field = ocean_nav.Field(ocean_nav_mex('field_new_analytic', options, obstacles), options);
        end
    end

    methods
        function obj = Field(handle, options)
            %FIELD Wraps a handle made by the gateway (use the static constructors).
            obj.Handle = handle;
            obj.Options = options;
        end

        function s = sample(obj, x_m, y_m, t_s)
            %SAMPLE Current at points (x_m, y_m) and times t_s (arrays of one size, or scalars):
            %medium (OceanNavMedium codes; land and outside the domain are not errors), u_mps,
            %v_mps (arrays of the points' shape), and jacobian_per_s(:, :, k) = d(u, v)/d(x, y)
            %at point k. One ocean_nav_field_sample_batch call for all the points.
            shape = ocean_nav.Field.shape_of(x_m, y_m, t_s);
            c = ocean_nav_mex('field_sample_batch', obj.Handle, x_m, y_m, t_s);
            s.medium = reshape(c.medium, shape);
            s.u_mps = reshape(c.u_mps, shape);
            s.v_mps = reshape(c.v_mps, shape);
            n = numel(c.u_mps);
            s.jacobian_per_s = reshape([c.du_dx_per_s, c.dv_dx_per_s, c.du_dy_per_s, c.dv_dy_per_s]', 2, 2, n);
        end

        function info = info(obj)
            %INFO Extent (m, and degrees when geographic), resolution, time span, time steps,
            %start time (Unix s) and reference point (ocean_nav_field_info).
            info = ocean_nav_mex('field_info', obj.Handle);
        end

        function [x_m, y_m, point_status] = lonlat_to_xy(obj, lon_deg, lat_deg)
            %LONLAT_TO_XY Longitude/latitude (degrees, arrays of one size) to the plane (m), in
            %one ocean_nav_field_lonlat_to_xy_batch call. Points that cannot be converted raise
            %'ocean_nav:OUTSIDE_DOMAIN', unless POINT_STATUS is asked for: then they are NaN,
            %with status 11 (OUTSIDE_DOMAIN; 0 = OK) per point.
            [x_m, y_m, point_status] = ocean_nav_mex('field_lonlat_to_xy_batch', obj.Handle, lon_deg, lat_deg);
            ocean_nav.Field.raise_unless_asked(point_status, nargout);
        end

        function [lon_deg, lat_deg, point_status] = xy_to_lonlat(obj, x_m, y_m)
            %XY_TO_LONLAT The plane (m, arrays of one size) to longitude/latitude (degrees), in
            %one ocean_nav_field_xy_to_lonlat_batch call; POINT_STATUS as in lonlat_to_xy.
            [lon_deg, lat_deg, point_status] = ocean_nav_mex('field_xy_to_lonlat_batch', obj.Handle, x_m, y_m);
            ocean_nav.Field.raise_unless_asked(point_status, nargout);
        end

        function delete(obj)
            %DELETE Releases the field (ocean_nav_field_free); runs once, when the object goes.
            if ~isempty(obj.Handle)
                ocean_nav_mex('field_free', obj.Handle);
            end
            obj.Handle = [];
        end
    end

    methods (Static, Access = private)
        function raise_unless_asked(point_status, nout)
            if nout < 3 && any(point_status(:) ~= 0)
                error('ocean_nav:OUTSIDE_DOMAIN', '%s (%d of %d points outside the domain)', ocean_nav_mex('last_error'), ...
                    nnz(point_status), numel(point_status));
            end
        end

        function shape = shape_of(varargin)
            shape = [1 1];
            for k = 1:numel(varargin)
                if ~isscalar(varargin{k})
                    shape = size(varargin{k});
                    return
                end
            end
        end
    end
end
