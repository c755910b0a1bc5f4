classdef Field < handle
    %OCEAN_NAV.FIELD A current field (an OceanNavField handle), released when the object is
    %deleted or cleared. Immutable once made.
    %   field = ocean_nav.Field.analytic('vortex', 'peak_speed_mps', 0.6, ...
    %                                    'obstacles', ocean_nav.obstacle('circle', 3800, 1200, 250));
    %   field = ocean_nav.Field.load_netcdf('WCOFS_subset.nc', 'cell_size_m', 2000);
    %   s = field.sample(x, y, t);   % s.medium, s.u_mps, s.v_mps, s.jacobian_per_s (arrays)
    %   info = field.info();  [x, y] = field.lonlat_to_xy(lon, lat);

    properties (SetAccess = private)
        Pointer     % lib.pointer to the OceanNavField (pass to calllib)
        Options     % the options it was made from (analytic fields)
    end

    methods (Static)
        function field = load_netcdf(path, varargin)
            %LOAD_NETCDF Loads the ocean current of a NetCDF file (ROMS/CROCO C-grid output or
            %a regular CF lat/lon product) onto a local east-north plane; name-value pairs
            %override ocean_nav.netcdf_options (box, time window, level, resolution, names).
            options = ocean_nav.netcdf_options(varargin{:});
            out = libpointer('voidPtrPtr');
            status = calllib('ocean_nav', 'ocean_nav_field_load_netcdf', char(path), options, out);
            ocean_nav.check(status, 'ocean_nav_field_load_netcdf');
            field = ocean_nav.Field(out.Value, options);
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
            count = numel(obstacles);
            if count == 0
                obstaclePtr = [];
            else
                obstaclePtr = libpointer('OceanNavObstaclePtr', obstacles);
            end
            out = libpointer('voidPtrPtr');
            status = calllib('ocean_nav', 'ocean_nav_field_new_analytic', options, obstaclePtr, uint64(count), out);
            ocean_nav.check(status, 'ocean_nav_field_new_analytic');
            field = ocean_nav.Field(out.Value, options);
        end
    end

    methods
        function obj = Field(pointer, options)
            %FIELD Wraps a handle made by the library (use the static constructors).
            obj.Pointer = pointer;
            obj.Options = options;
        end

        function s = sample(obj, x_m, y_m, t_s)
            %SAMPLE Current at points (x_m, y_m) and times t_s (arrays of one size, or scalars):
            %medium (OceanNavMedium codes; land and outside the domain are not errors), u_mps,
            %v_mps, and jacobian_per_s(:, :, k) = d(u, v)/d(x, y) at point k.
            [x_m, y_m, t_s] = ocean_nav.Field.expand(x_m, y_m, t_s);
            n = numel(x_m);
            s.medium = zeros(size(x_m), 'int32');
            s.u_mps = zeros(size(x_m));
            s.v_mps = zeros(size(x_m));
            s.jacobian_per_s = zeros(2, 2, n);
            out = libstruct('OceanNavCurrentSample');
            for k = 1:n
                status = calllib('ocean_nav', 'ocean_nav_field_sample', obj.Pointer, x_m(k), y_m(k), t_s(k), out);
                ocean_nav.check(status, 'ocean_nav_field_sample');
                s.medium(k) = out.medium;
                s.u_mps(k) = out.u_mps;
                s.v_mps(k) = out.v_mps;
                s.jacobian_per_s(:, :, k) = [out.du_dx_per_s, out.du_dy_per_s; out.dv_dx_per_s, out.dv_dy_per_s];
            end
        end

        function info = info(obj)
            %INFO Extent (m, and degrees when geographic), resolution, time span, time steps,
            %start time (Unix s) and reference point (ocean_nav_field_info).
            out = libstruct('OceanNavFieldInfo', struct('struct_size', ocean_nav.struct_size('OceanNavFieldInfo')));
            status = calllib('ocean_nav', 'ocean_nav_field_info', obj.Pointer, out);
            ocean_nav.check(status, 'ocean_nav_field_info');
            info = get(out);
        end

        function [x_m, y_m] = lonlat_to_xy(obj, lon_deg, lat_deg)
            %LONLAT_TO_XY Longitude/latitude (degrees, arrays of one size) to the plane (m).
            [lon_deg, lat_deg] = ocean_nav.Field.expand(lon_deg, lat_deg, 0);
            x_m = zeros(size(lon_deg));
            y_m = zeros(size(lon_deg));
            px = libpointer('doublePtr', 0);
            py = libpointer('doublePtr', 0);
            for k = 1:numel(lon_deg)
                status = calllib('ocean_nav', 'ocean_nav_field_lonlat_to_xy', obj.Pointer, lon_deg(k), lat_deg(k), px, py);
                ocean_nav.check(status, 'ocean_nav_field_lonlat_to_xy');
                x_m(k) = px.Value;
                y_m(k) = py.Value;
            end
        end

        function [lon_deg, lat_deg] = xy_to_lonlat(obj, x_m, y_m)
            %XY_TO_LONLAT The plane (m, arrays of one size) to longitude/latitude (degrees).
            [x_m, y_m] = ocean_nav.Field.expand(x_m, y_m, 0);
            lon_deg = zeros(size(x_m));
            lat_deg = zeros(size(x_m));
            plon = libpointer('doublePtr', 0);
            plat = libpointer('doublePtr', 0);
            for k = 1:numel(x_m)
                status = calllib('ocean_nav', 'ocean_nav_field_xy_to_lonlat', obj.Pointer, x_m(k), y_m(k), plon, plat);
                ocean_nav.check(status, 'ocean_nav_field_xy_to_lonlat');
                lon_deg(k) = plon.Value;
                lat_deg(k) = plat.Value;
            end
        end

        function delete(obj)
            %DELETE Releases the field (ocean_nav_field_free); runs once, when the object goes.
            if ~isempty(obj.Pointer) && libisloaded('ocean_nav')
                calllib('ocean_nav', 'ocean_nav_field_free', obj.Pointer);
            end
            obj.Pointer = [];
        end
    end

    methods (Static, Access = private)
        function [x, y, t] = expand(x, y, t)
            args = {x, y, t};
            shape = [1 1];
            for k = 1:3
                if ~isscalar(args{k})
                    shape = size(args{k});
                    break
                end
            end
            for k = 1:3
                if isscalar(args{k})
                    args{k} = repmat(args{k}, shape);
                elseif ~isequal(size(args{k}), shape)
                    error('ocean_nav:INVALID_ARGUMENT', 'x_m, y_m and t_s must be scalars or arrays of one size');
                end
            end
            [x, y, t] = args{:};
        end
    end
end
